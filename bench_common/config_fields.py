"""The metadata of a configuration field, as the strict loader in rcm_hil.config reads it.

Every configuration dataclass field carries ``metadata["doc"]`` (what it is, its unit) and,
where a range makes sense, ``metadata["min"]`` / ``metadata["max"]`` (docs/conventions.md).
"""


def field_doc(text: str, low: float | None = None, high: float | None = None) -> dict[str, object]:
    """A configuration field's metadata: its doc ``text`` and its inclusive range ``low`` …
    ``high`` (in the field's own unit; None: no bound on that side)."""
    meta: dict[str, object] = {"doc": text}
    if low is not None:
        meta["min"] = low
    if high is not None:
        meta["max"] = high
    return meta
