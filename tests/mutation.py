"""Helpers shared by the seeded mutation corpora of scenario and plan files."""

import re


def named_in(message, word):
    """The dotted path quoted after ``word`` ("key" or "field") in an error message, or None."""
    found = re.search(rf"{word} '([^']+)'", message)
    return found.group(1) if found else None


def is_ancestor(ancestor, path):
    """Whether the dotted/indexed ``ancestor`` is ``path`` itself or one of its parents."""
    return path == ancestor or path.startswith(ancestor + ".") or path.startswith(ancestor + "[")
