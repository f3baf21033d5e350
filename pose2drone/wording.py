"""Counts and articles in messages: "1 frame", "2 frames", "an any-view gesture"."""

from __future__ import annotations


def noun(count: int, word: str, many: str | None = None) -> str:
    """The noun in the number of the count (many: an irregular plural): "key", "keys"."""
    return word if count == 1 else many or word + "s"


def plural(count: int, word: str, many: str | None = None) -> str:
    """The count with its noun in the right number (many: an irregular plural)."""
    return f"{count} {noun(count, word, many)}"


def article(phrase: str) -> str:
    """The phrase with "a" or "an" before it, by its first letter's sound (vowel letters)."""
    return f"{'an' if phrase[:1].lower() in 'aeiou' else 'a'} {phrase}"
