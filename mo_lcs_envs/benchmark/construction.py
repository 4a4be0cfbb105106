"""How the harness calls a constructor it did not write: with what it passes and the user's config,
checked against the signature first, so that a config mistake is a one-line error naming it and an
error raised inside the constructor still reaches the user as itself."""

from __future__ import annotations

import dataclasses
import inspect
from collections.abc import Callable
from typing import Any


def call_checked(
    function: Callable[..., Any],
    label: str,
    args: tuple[Any, ...],
    harness: dict[str, Any],
    config: dict[str, Any],
    *,
    offers: str,
) -> Any:
    """``function(*args, **harness, **config)``: a third party's constructor called with what the harness
    passes and the user's config. A call that does not fit its signature (a config key it does not take,
    an argument nobody gives) is a ``ValueError`` naming ``label`` and the problem, found by binding the
    arguments to the signature before the call: so a ``TypeError`` raised inside the constructor, a bug
    of its own, still reaches the user as itself instead of as a misleading config error."""
    try:
        signature = inspect.signature(function)
    except (TypeError, ValueError):  # no signature to check against (a builtin): the call is the check
        return function(*args, **harness, **config)
    parameters = signature.parameters
    kinds = inspect.Parameter
    positional = [
        n for n, p in parameters.items() if p.kind in (kinds.POSITIONAL_ONLY, kinds.POSITIONAL_OR_KEYWORD)
    ]
    given = {*positional[: len(args)], *harness}
    settable = [
        n
        for n, p in parameters.items()
        if p.kind in (kinds.POSITIONAL_OR_KEYWORD, kinds.KEYWORD_ONLY) and n not in given
    ]
    takes_any = any(p.kind is kinds.VAR_KEYWORD for p in parameters.values())
    clash = sorted(set(config) & given)
    if clash:
        raise ValueError(
            f"{label}: the config cannot set {', '.join(map(repr, clash))}, the harness passes it"
        )
    unknown = [] if takes_any else sorted(set(config) - set(settable))
    if unknown:
        raise ValueError(
            f"{label} takes no argument(s) {', '.join(map(repr, unknown))}; it takes: "
            f"{', '.join(settable) or 'no config'}"
        )
    missing = [
        n
        for n, p in parameters.items()
        if p.default is p.empty
        and p.kind not in (kinds.VAR_POSITIONAL, kinds.VAR_KEYWORD)
        and n not in given
        and n not in config
    ]
    if missing:
        raise ValueError(
            f"{label} needs argument(s) {', '.join(map(repr, missing))}, which the harness does not pass (it "
            f"passes {offers}): set them in the config or give them a default"
        )
    try:
        signature.bind(*args, **harness, **config)
    except TypeError as error:  # any other misfit (a positional-only parameter ...): Python's own words
        raise ValueError(f"{label} cannot be called by the harness: {error}") from None
    return function(*args, **harness, **config)


def baseline_config(config_cls: Any, config: dict[str, Any]) -> Any:
    """``<Agent>Config(**config)``; a ``"preset"`` key names a thesis preset classmethod to start from."""
    values = dict(config)
    preset = values.pop("preset", None)
    fields = {f.name for f in dataclasses.fields(config_cls)}
    unknown = sorted(set(values) - fields)
    if unknown:  # a typo must not surface as a TypeError from deep inside a worker
        raise ValueError(
            f"{config_cls.__name__} has no field(s) {', '.join(map(repr, unknown))}; its fields: "
            f"{', '.join(sorted(fields))} (and 'preset')"
        )
    if preset is None:
        return config_cls(**values)
    factory: Any = getattr(config_cls, preset, None)
    if not callable(factory):
        raise ValueError(f"{config_cls.__name__} has no preset {preset!r}")
    preset_config: Any = factory()
    return dataclasses.replace(preset_config, **values)
