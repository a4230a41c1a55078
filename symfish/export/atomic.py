"""Atomic file writes for the exporters (the implementation is :mod:`symfish.infra.atomic`)."""

from symfish.infra.atomic import atomic_write_bytes, atomic_write_text

__all__ = ["atomic_write_bytes", "atomic_write_text"]
