"""Moved to :mod:`symfish.infra.atomic`; this path warns once and is removed in symfish 0.3."""

from symfish.infra.lazy import moved_module

__getattr__, __dir__ = moved_module(__name__)
