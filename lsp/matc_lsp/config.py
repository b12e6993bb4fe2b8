"""Server options: from initializationOptions and workspace/didChangeConfiguration.

Settings arrive either flat (`{"debounce_ms": 150}`) or under a `matc` section
(`{"matc": {"debounce_ms": 150}}`, what VS Code sends). A bad value falls back to
its default and yields a warning for the user; it never raises.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

DEFAULT_DEBOUNCE_MS = 200
MAX_DEBOUNCE_MS = 10_000


@dataclass(frozen=True)
class Config:
    debounce_ms: int = DEFAULT_DEBOUNCE_MS

    @property
    def debounce_seconds(self) -> float:
        return self.debounce_ms / 1000.0


def parse_config(settings: Any, current: Config | None = None) -> tuple[Config, list[str]]:
    """The options in `settings` over `current` (or the defaults), and warnings."""
    base = current or Config()
    warnings: list[str] = []
    if settings is None:
        return base, warnings
    if isinstance(settings, dict) and isinstance(settings.get("matc"), dict):
        settings = settings["matc"]
    if not isinstance(settings, dict):
        return Config(), [
            f"matc: settings must be an object, got {_show(settings)}; using defaults"
        ]
    debounce = base.debounce_ms
    if "debounce_ms" in settings:
        value = settings["debounce_ms"]
        if isinstance(value, int) and not isinstance(value, bool) and 0 <= value <= MAX_DEBOUNCE_MS:
            debounce = value
        else:
            debounce = DEFAULT_DEBOUNCE_MS
            warnings.append(
                f"matc: debounce_ms must be an integer from 0 to {MAX_DEBOUNCE_MS}, "
                f"got {_show(value)}; using {DEFAULT_DEBOUNCE_MS}"
            )
    return Config(debounce_ms=debounce), warnings


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."
