"""The one base class for every error expnet raises on purpose.

The CLI turns any ``ExpnetError`` into a single line and a non-zero exit.
"""

from __future__ import annotations


class ExpnetError(Exception):
    """Base of expnet's own errors: the message says what is wrong and what would be right."""
