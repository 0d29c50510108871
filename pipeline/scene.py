"""Scenes: what to simulate, parsed and validated before any work starts.

A scene is a YAML mapping (see ``params/scenes/``). :func:`load_scene` reads it with a
safe loader, applies ``--set`` overrides, and validates it into the frozen, typed scene
class of its model (:mod:`pipeline.models.registry`). Every problem is reported as one line
naming the key, the value and what is allowed (:class:`SceneError`); nothing is run before
validation has passed.

This module knows what every scene shares (:mod:`pipeline.schema`) and asks each model's
spec for the rest: its schema, its consistency rules and its sweep axes. Only the effects a
scene lists are simulated: the ``effects`` mapping is the whole of the randomness a run
draws.
"""

from __future__ import annotations

import difflib
import os
import re
import stat
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ValidationError

from . import sweeps
from .errors import SceneError
from .models.registry import SPECS, Scene, spec_of
from .schema import MAX_STRING

MODELS = tuple(SPECS)

# Limits on untrusted scene files (a scene is a few hundred bytes to a few kB)
MAX_SCENE_BYTES = 64 * 1024
MAX_SCENE_NODES = 10_000  # values after alias expansion


# --- errors as one line ---------------------------------------------------------------------


def _fields_at(cls: type[BaseModel], loc: tuple) -> list[str]:
    """Valid keys of the mapping at ``loc`` inside ``cls`` (for 'did you mean')."""
    for part in loc:
        field = cls.model_fields.get(str(part))
        if field is None:
            return []
        ann = field.annotation
        nxt = None
        for cand in (*getattr(ann, "__args__", ()), ann):
            if isinstance(cand, type) and issubclass(cand, BaseModel):
                nxt = cand
                break
        if nxt is None:
            return []
        cls = nxt
    return list(cls.model_fields)


def _given(raw: Any, loc: tuple) -> Any:
    """The value the user wrote at ``loc`` (pydantic reports the converted one)."""
    for part in loc:
        try:
            raw = raw[part]
        except (KeyError, IndexError, TypeError):
            return None
    return raw


def _one_line(cls: type[BaseModel], err: dict, raw: Any = None) -> str:
    loc = tuple(p for p in err["loc"] if not isinstance(p, int) or err["type"] != "extra_forbidden")
    key = ".".join(str(p) for p in err["loc"])
    value = err.get("input")
    given = _given(raw, tuple(err["loc"]))
    if given is not None and not isinstance(given, Mapping | list):
        value = given
    if err["type"] == "extra_forbidden":
        parent, bad = loc[:-1], str(loc[-1])
        valid = _fields_at(cls, parent)
        if parent == ("effects",):
            models = cls.model_fields["model"].annotation.__args__
            loads = cls.__name__ == "LoadsScene"
            what = "a design-load scene (silo and bulk)" if loads else f"model {models[0]!r}"
            other = [
                m
                for m, s in SPECS.items()
                if s.scene is not cls and bad in _fields_at(s.scene, ("effects",))
            ]
            where = ""
            if other:
                where = (
                    f"; it is an effect of model {other[0]!r} scenes without silo and bulk"
                    if loads
                    else f" (it belongs to model {other[0]!r})"
                )
            return f"effects.{bad}: not an effect of {what}{where}; allowed: {', '.join(valid)}"
        if parent == ("sweep",):
            model = cls.model_fields["model"].annotation.__args__[0]
            return f"sweep.{bad}: not a sweep axis of model {model!r}; allowed: {', '.join(valid)}"
        hint = difflib.get_close_matches(bad, valid, n=1)
        did = f"; did you mean {hint[0]!r}?" if hint else ""
        return f"{key}: unknown key{did} (valid keys: {', '.join(valid)})"
    msg = err["msg"]
    if msg.startswith("Value error, "):
        msg = msg[len("Value error, ") :]
    shown = "" if isinstance(value, Mapping) else f" = {value!r}"
    return f"{key}{shown}: {msg}"


# --- the rules every scene keeps -------------------------------------------------------------


def _check_sweep(scene: Scene) -> None:
    if scene.sweep is None:
        return
    for axis, values in scene.sweep:
        if values is not None and len(values) == 0:
            raise SceneError(f"sweep.{axis} = []: give at least one value")
    sweeps.check(sweep_axes(scene))


def _check_output(scene: Scene) -> None:
    """An output that keeps something: at least one field, at least one depth."""
    out = getattr(scene, "output", None)
    if out is None:
        return
    if getattr(out, "fields", None) == ():
        allowed = type(out).model_fields["fields"].annotation.__args__[0].__args__
        raise SceneError(
            f"output.fields = []: keeps nothing; give at least one of {', '.join(allowed)}"
        )
    for key in ("y", "x"):
        if getattr(out, key, None) == ():
            raise SceneError(
                f"output.{key} = []: keeps no level; give at least one value, or leave "
                f"output.{key} out to keep them all"
            )


# --- public API -----------------------------------------------------------------------------


def validate(raw: Mapping[str, Any]) -> Scene:
    """Validate a scene mapping into a frozen :data:`Scene`.

    Raises
    ------
    SceneError
        With one line naming the first offending key, its value and what is allowed.
    """
    if not isinstance(raw, Mapping):
        raise SceneError(f"scene: must be a mapping of keys, got {type(raw).__name__}")
    if "silo" in raw or "bulk" in raw:
        raise SceneError(
            "scene: has silo/bulk sections, a design-load scene: run it with binstress loads"
        )
    model = raw.get("model")
    if not isinstance(model, str) or model not in SPECS:
        hint = difflib.get_close_matches(str(model), MODELS, n=1)
        did = f"; did you mean {hint[0]!r}?" if hint else ""
        raise SceneError(f"model = {model!r}: must be one of {', '.join(MODELS)}{did}")
    spec = SPECS[model]
    scene = validate_model(spec.scene, raw)
    _check_output(scene)
    spec.check(scene)
    _check_sweep(scene)
    # ensemble.chunk: auto stays as written; a run point resolves it from the problem it
    # builds (pipeline.point), and the scene a result records holds the number that ran
    return scene


def validate_model(cls: type[BaseModel], raw: Mapping[str, Any]) -> Any:
    """``cls.model_validate(raw)``, its first error as one :class:`SceneError` line."""
    try:
        return cls.model_validate(dict(raw))
    except ValidationError as exc:
        errors = exc.errors()
        # an unknown key first: 'materail' is the cause of 'material: Field required'
        errors.sort(key=lambda e: e["type"] != "extra_forbidden")
        raise SceneError(_one_line(cls, errors[0], raw)) from None


class _Loader(yaml.SafeLoader):
    """The safe loader, stricter: duplicate keys are refused, and floats are read as YAML 1.2
    reads them (``1e6`` is a number, not the string PyYAML's YAML 1.1 makes of it)."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


def _mapping_without_duplicates(loader: _Loader, node: yaml.MappingNode) -> dict:
    loader.flatten_mapping(node)
    seen = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=False)
        try:
            duplicate = key in seen
        except TypeError:  # an unhashable key: the constructor below says so
            break
        if duplicate:
            raise SceneError(
                f"{key}: duplicate key (line {key_node.start_mark.line + 1}); give each key once"
            )
        seen.add(key)
    return loader.construct_mapping(node, deep=True)


_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _mapping_without_duplicates)


def _yaml_error(exc: yaml.YAMLError) -> str:
    """One line from a YAML error: the problem and where."""
    problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
    mark = getattr(exc, "problem_mark", None)
    where = f" (line {mark.line + 1}, column {mark.column + 1})" if mark is not None else ""
    return f"{problem}{where}"


def _check_size(obj: Any, where: str = "scene") -> None:
    """Refuse a structure that expands (through aliases) beyond MAX_SCENE_NODES values, or
    holds a string longer than MAX_STRING: checked by a walk that stops at the limit, so an
    'alias bomb' costs nothing to refuse."""
    budget = [MAX_SCENE_NODES]

    def walk(x: Any, path: str) -> None:
        budget[0] -= 1
        if budget[0] < 0:
            raise SceneError(
                f"{where}: more than {MAX_SCENE_NODES} values after expanding its aliases; "
                "a scene is a few dozen"
            )
        if isinstance(x, str) and len(x) > MAX_STRING:
            raise SceneError(
                f"{path}: a string of {len(x)} characters; at most {MAX_STRING} are allowed"
            )
        if isinstance(x, Mapping):
            for k, v in x.items():
                walk(k, path)
                walk(v, f"{path}.{k}" if path != where else str(k))
        elif isinstance(x, list | tuple):
            for v in x:
                walk(v, path)

    walk(obj, where)


def parse_yaml(text: str, where: str = "scene") -> Any:
    """Parse untrusted YAML text: safe loader, no duplicate keys, bounded expansion."""
    try:
        data = yaml.load(text, Loader=_Loader)
    except yaml.YAMLError as exc:
        raise SceneError(f"{where}: not valid YAML: {_yaml_error(exc)}") from None
    except RecursionError:
        raise SceneError(f"{where}: nested too deeply") from None
    except SceneError:  # a duplicate key, said by the constructor
        raise
    except ValueError as exc:  # an integer beyond Python's limit on digits (4300)
        raise SceneError(
            f"{where}: not a usable number ({str(exc).split(':')[0]}); a scene's numbers "
            "have a few digits"
        ) from None
    _check_size(data, where)
    return data


def parse_override(text: str) -> tuple[list[str], Any]:
    """Split ``a.b.c=value`` into its key path and a YAML-parsed (safe) value."""
    if "=" not in text:
        raise SceneError(f"--set {text!r}: expected KEY.PATH=VALUE")
    key, value = text.split("=", 1)
    parts = key.strip().split(".")
    if not all(re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", p) for p in parts):
        raise SceneError(f"--set {text!r}: key must be dotted names like material.phi")
    return parts, parse_yaml(value, where=f"--set {key.strip()}")


def apply_overrides(raw: Mapping[str, Any], overrides: Iterable[str]) -> dict[str, Any]:
    """Return a copy of ``raw`` with each ``KEY.PATH=VALUE`` override applied."""
    _check_size(raw)
    out = _deep_copy(raw)
    for text in overrides:
        parts, value = parse_override(text)
        node = out
        for p in parts[:-1]:
            nxt = node.get(p)
            if nxt is None:
                nxt = node[p] = {}
            if not isinstance(nxt, dict):
                raise SceneError(f"--set {text!r}: {p!r} is not a mapping")
            node = nxt
        node[parts[-1]] = value
    return out


def _deep_copy(obj: Any) -> Any:
    if isinstance(obj, Mapping):
        return {k: _deep_copy(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_deep_copy(v) for v in obj]
    return obj


def read_yaml(path: str | Path) -> dict[str, Any]:
    """Read a scene file: a regular file of at most MAX_SCENE_BYTES of UTF-8 text, parsed
    with the safe loader (no tags, no object construction, no duplicate keys)."""
    path = Path(path)
    name = str(path)
    try:
        st = os.stat(path)
    except OSError as exc:
        raise SceneError(f"scene file {name!r}: cannot be read ({exc.strerror})") from None
    if not stat.S_ISREG(st.st_mode):
        raise SceneError(f"scene file {name!r}: not a regular file")
    if st.st_size > MAX_SCENE_BYTES:
        raise SceneError(
            f"scene file {name!r}: {st.st_size} bytes; a scene is at most {MAX_SCENE_BYTES}"
        )
    try:
        with open(path, "rb") as f:
            data = f.read(MAX_SCENE_BYTES + 1)
    except OSError as exc:
        raise SceneError(f"scene file {name!r}: cannot be read ({exc.strerror})") from None
    if len(data) > MAX_SCENE_BYTES:
        raise SceneError(f"scene file {name!r}: more than {MAX_SCENE_BYTES} bytes")
    if data.startswith((b"\xff\xfe", b"\xfe\xff")):
        raise SceneError(f"scene file {name!r}: UTF-16 text; save it as UTF-8")
    if b"\0" in data:
        raise SceneError(f"scene file {name!r}: binary data, not a YAML text file")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise SceneError(
            f"scene file {name!r}: not UTF-8 text (byte {exc.start}); save it as UTF-8"
        ) from None
    raw = parse_yaml(text.removeprefix("\ufeff"), where=f"scene file {name!r}")
    if not isinstance(raw, dict):
        raise SceneError(f"scene file {name!r}: must hold a mapping of keys")
    return raw


def load_scene(path: str | Path, overrides: Iterable[str] = ()) -> Scene:
    """Read, override and validate a scene file."""
    return validate(apply_overrides(read_yaml(path), overrides))


def scene_yaml(scene: Scene) -> str:
    """The scene as canonical YAML text (what a result file records)."""
    return scene.yaml()


def random_effects(scene: Scene) -> list[str]:
    """Names of what the scene draws random numbers for (the listed effects of non-zero
    strength, and a model's own randomness): the only randomness drawn."""
    return scene.random_parts()


def sweep_axes(scene: Scene) -> dict[str, tuple]:
    """The scene's swept axes and their values, in the model's axis order."""
    if scene.sweep is None:
        return {}
    return {a: getattr(scene.sweep, a) for a in spec_of(scene).sweep if getattr(scene.sweep, a)}


def sweep_points(scene: Scene) -> list[Scene]:
    """Expand ``sweep`` into one validated scene per combination (the scene itself if none).

    Each axis of the model's spec says how its value enters the scene (``phi`` and ``delta``
    set the material; a spread or an intensity sets every listed effect). Points and their
    names come from :mod:`pipeline.sweeps`, as the workflow's do.
    """
    if scene.sweep is None:
        return [scene]
    spec = spec_of(scene)
    base = scene.model_dump(mode="json", exclude_none=True)
    base.pop("sweep")
    points = []
    for point in sweeps.expand(sweep_axes(scene)):
        raw = _deep_copy(base)
        for axis, value in point.items():
            spec.sweep[axis].apply(raw, value)
        raw["name"] = f"{scene.name}_{sweeps.label(point)}"
        points.append(validate(raw))
    return points
