"""Keyword options as the flag pairs the compiled module takes."""

from typing import Any, Dict, List, Optional, Tuple


def _pairs(options: Dict[str, Any]) -> List[Tuple[str, Optional[str]]]:
    """Keyword options as (flag name, value) pairs: True turns a switch
    on, None and False leave an option at its default, a list or tuple
    repeats the flag."""
    pairs: List[Tuple[str, Optional[str]]] = []
    for name, value in options.items():
        if value is None or value is False:
            continue
        if value is True:
            pairs.append((name, None))
        elif isinstance(value, (list, tuple)):
            pairs.extend((name, str(v)) for v in value)
        else:
            pairs.append((name, str(value)))
    return pairs
