"""The key table of config/README.md, generated from the schema (the models are the truth).

    python -m engine.config_docs            print the Markdown tables
    python -m engine.config_docs --write    replace the generated block in config/README.md
    genios config keys                      the same as the first

One row per key: its path in the file (`gliders[].glider.speed_mps`), type, default,
bounds and the description written at its field. tests/engine/test_config_docs.py
fails when the README and the schema disagree.
"""
from __future__ import annotations

import sys
import types
import typing
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal, Union

import annotated_types
from pydantic import BaseModel
from pydantic_core import PydanticUndefined

from engine.schema import DocType, NotEmpty, show_number

BEGIN = "<!-- BEGIN generated key table: python -m engine.config_docs --write; edit the schema, not this -->"
END = "<!-- END generated key table -->"
README = Path(__file__).resolve().parent.parent / "config" / "README.md"


@dataclass(frozen=True)
class Row:
    path: str
    type: str
    default: str
    bounds: str
    description: str


def key_table() -> str:
    """The Markdown of every key: engine settings, simulation settings, flow types."""
    from engine.config import ConfigFile
    from engine.flow.spec import FLOW_MODELS
    from engine.settings.simulation import SimulationSettings

    flow_rows: list[Row] = []
    for name, model in FLOW_MODELS.items():
        flow_rows.append(Row(f"type: {name}", "", "", "", _doc(model)))
        flow_rows.extend(r for r in model_rows(model, name) if r.path != f"{name}.type")
    parts = [
        "### Engine settings", "",
        _table([r for r in model_rows(ConfigFile, "") if not r.path.startswith("simulation.")]), "",
        "### Simulation settings (`simulation:`)", "", _table(model_rows(SimulationSettings, "simulation")), "",
        "### Flow types (any `flow:`)", "",
        "Every flow mapping has a `type` and only its type's keys; a flow inside a flow "
        "(`sum.fields`, `bounded.field`) is any of these.", "", _table(flow_rows),
    ]
    return "\n".join(parts)


def model_rows(model: type[BaseModel], prefix: str) -> list[Row]:
    rows: list[Row] = []
    for name, info in model.model_fields.items():
        path = f"{prefix}.{name}" if prefix else name
        metadata = list(info.metadata)
        annotation, optional = _strip_optional(info.annotation)
        annotation, inner = _strip_annotated(annotation)
        metadata += inner
        listed = typing.get_origin(annotation) is list
        item = typing.get_args(annotation)[0] if listed else annotation
        item, item_meta = _strip_annotated(item)
        doc_type = _find(metadata + item_meta if not listed else metadata, DocType) or _find(item_meta, DocType)
        union = _union_members(item)
        row_type = _type_name(item, doc_type, union)
        if listed:
            row_type = "list of " + {"mapping": "mappings", "flow (see Flow types)": "flows"}.get(row_type, row_type)
        if optional:
            row_type += ", optional"
        rows.append(Row(path, row_type, _default(info), _bounds(metadata + (item_meta if not listed else [])),
                        info.description or ""))
        if _is_model(item):
            rows.extend(model_rows(item, path + ("[]" if listed else "")))
        elif union and (doc_type is None or doc_type.name != "flow"):
            for member in union:
                kind = _literal_values(member.model_fields["type"].annotation)[0]
                rows.append(Row(f"{path} (type: {kind})", "", "", "", _doc(member)))
                rows.extend(r for r in model_rows(member, path) if r.path != f"{path}.type")
    return rows


def _table(rows: list[Row]) -> str:
    lines = ["| key | type | default | bounds | description |", "|---|---|---|---|---|"]
    for r in rows:
        cells = [f"`{r.path}`" if not r.path.startswith("type: ") else f"**`{r.path}`**", r.type, r.default,
                 r.bounds, r.description]
        lines.append("| " + " | ".join(_cell(c) for c in cells) + " |")
    return "\n".join(lines)


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def _doc(model: type) -> str:
    return " ".join((model.__doc__ or "").split())


def _strip_optional(annotation: Any) -> tuple[Any, bool]:
    if typing.get_origin(annotation) in (Union, types.UnionType):
        args = [a for a in typing.get_args(annotation) if a is not type(None)]
        if len(args) == 1 and len(typing.get_args(annotation)) == 2:
            return args[0], True
    return annotation, False


def _strip_annotated(annotation: Any) -> tuple[Any, list]:
    metadata: list = []
    while typing.get_origin(annotation) is typing.Annotated:
        metadata = list(annotation.__metadata__) + metadata
        annotation = annotation.__origin__
    return annotation, metadata


def _union_members(annotation: Any) -> list[type[BaseModel]]:
    if typing.get_origin(annotation) not in (Union, types.UnionType):
        return []
    members = [_strip_annotated(a)[0] for a in typing.get_args(annotation)]
    return members if all(_is_model(m) for m in members) else []


def _is_model(x: Any) -> bool:
    return isinstance(x, type) and issubclass(x, BaseModel)


def _find(metadata: list, kind: type) -> Any:
    return next((m for m in metadata if isinstance(m, kind)), None)


def _literal_values(annotation: Any) -> tuple:
    return typing.get_args(annotation) if typing.get_origin(annotation) is Literal else ()


def _type_name(annotation: Any, doc_type: DocType | None, union: list) -> str:
    if doc_type is not None:
        return {"flow": "flow (see Flow types)"}.get(doc_type.name, doc_type.name) if not union or \
            doc_type.name == "flow" else "mapping with a type: " + " | ".join(
                _literal_values(m.model_fields["type"].annotation)[0] for m in union)
    values = _literal_values(annotation)
    if values:
        return " | ".join(str(v) for v in values)
    if _is_model(annotation):
        return "mapping"
    return {float: "number", int: "whole number", bool: "true/false", str: "text"}.get(annotation, str(annotation))


def _default(info: Any) -> str:
    if info.default_factory is not None:
        value = info.default_factory()
    elif info.default is PydanticUndefined:
        return "required"
    else:
        value = info.default
    if value is None:
        return ""
    if isinstance(value, BaseModel):
        return ""  # a section: its keys' defaults are on their rows
    return f"`{_yaml(value)}`"


def _yaml(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return show_number(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_yaml(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k}: {_yaml(v)}" for k, v in value.items()) + "}"
    return str(value)


def _bounds(metadata: list) -> str:
    found: dict[str, Any] = {}
    for m in metadata:
        for key in ("gt", "ge", "lt", "le", "min_length", "max_length"):
            if isinstance(m, getattr(annotated_types, {"gt": "Gt", "ge": "Ge", "lt": "Lt", "le": "Le",
                                                       "min_length": "MinLen", "max_length": "MaxLen"}[key])):
                found[key] = getattr(m, key)
        if isinstance(m, NotEmpty):
            found["min_length"] = 1
    n = {k: show_number(float(v)) for k, v in found.items()}
    parts = []
    if "ge" in n and "le" in n:
        parts.append(f"{n['ge']}..{n['le']}")
    else:
        parts += [f"{sign} {n[key]}" for key, sign in (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<="))
                  if key in n]
        if "gt" in n and "le" in n:
            parts = [f"> {n['gt']}, <= {n['le']}"]
    if "min_length" in n and "max_length" in n:
        parts.append(f"{n['min_length']}..{n['max_length']} items")
    elif "min_length" in n:
        parts.append(f"{n['min_length']} or more")
    elif "max_length" in n:
        parts.append(f"at most {n['max_length']} items")
    return ", ".join(parts)


def readme_block(text: str) -> str | None:
    """The generated block of a README's text (between the markers), or None."""
    if BEGIN not in text or END not in text:
        return None
    return text.split(BEGIN, 1)[1].split(END, 1)[0].strip("\n")


def write_readme(path: Path = README) -> bool:
    """Replace the generated block of `path`; True if it changed."""
    text = path.read_text(encoding="utf-8")
    if readme_block(text) is None:
        raise SystemExit(f"{path}: no generated block (the lines {BEGIN!r} and {END!r})")
    head, rest = text.split(BEGIN, 1)
    tail = rest.split(END, 1)[1]
    new = f"{head}{BEGIN}\n{key_table()}\n{END}{tail}"
    if new != text:
        path.write_text(new, encoding="utf-8")
    return new != text


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if args[:1] == ["--write"]:
        path = Path(args[1]) if len(args) > 1 else README
        print(f"{path}: {'updated' if write_readme(path) else 'already up to date'}")
        return 0
    print(key_table())
    return 0


if __name__ == "__main__":
    sys.exit(main())
