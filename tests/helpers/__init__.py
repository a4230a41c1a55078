"""Helpers shared by the test folders, imported as ``tests.helpers.<topic>`` (no ``sys.path`` edits).

Test modules import helpers from here, never from each other.
"""
