"""``python -m symfish.cli``: the ``symfish`` command."""

import sys

from symfish.cli import main

sys.exit(main())
