"""One-line renderings of values for error messages (:func:`short_repr`)."""

from __future__ import annotations

__all__ = ["short_repr"]


def _bounded_repr(value, budget: int) -> str:
    """repr of ``value`` that stops after about ``budget`` characters, whatever its size."""
    if isinstance(value, str):
        return repr(value[: budget + 2])
    if isinstance(value, bool) or value is None:
        return repr(value)
    if isinstance(value, int):
        if value.bit_length() > 3 * budget:
            return f"<an integer of {value.bit_length()} bits>"
        return repr(value)
    if isinstance(value, (list, tuple, dict)):
        items = value.items() if isinstance(value, dict) else value
        opening, closing = {dict: "{}", tuple: "()"}.get(type(value), "[]")
        parts, used = [], 1
        for item in items:
            if used > budget:
                parts.append("...")
                break
            if isinstance(value, dict):
                text = f"{_bounded_repr(item[0], budget - used)}: "
                text += _bounded_repr(item[1], budget - used - len(text))
            else:
                text = _bounded_repr(item, budget - used)
            parts.append(text)
            used += len(text) + 2
        return opening + ", ".join(parts) + closing
    text = repr(value)
    return text[: budget + 2]


def short_repr(value, limit: int = 60) -> str:
    """A one-line rendering of ``value``, cut to ``limit`` characters (never renders more
    than about ``limit`` characters of a big value, so a huge input cannot blow up a
    message)."""
    text = _bounded_repr(value, limit + 8)
    text = " ".join(text.split())
    text = "".join(c if c.isprintable() else "?" for c in text)  # no terminal controls
    if len(text) <= limit:
        return text
    if text.startswith("["):
        cut = text.rfind(", ", 0, limit - 5)
        head = text[:cut] if cut > 0 else text[: limit - 5]
        return head + ", ...]"
    return text[: limit - 4] + " ..."
