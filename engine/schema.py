"""The one way GENIoS reads a configuration file: YAML with line numbers into pydantic models.

Every section of a file (engine keys in `engine.config`, flows in `engine.flow.spec`,
the simulator in `engine.gsim.config`) is a pydantic model built from the pieces here:

- `SchemaModel`: the base class. Unknown keys are refused, models are frozen.
- Field types whose mistakes read well: `Number`, `Whole`, `Flag`, `Text`, `Position`,
  `Pair`, `Polygon`, `ConfigPath` (resolved from the config file's folder through the
  validation context), `GliderName`, `Epoch`, `UtcTime`.
- `problem()` / `problems()`: raise these from a validator to report pilot sentences,
  each at a key below the model (`minor_mps`, `targets[1]`).
- `cross_checks(data, handler, *checks)`: checks that compare keys (unique names, a
  value against another section) and must run even when other keys fail;
  `cross_checked(*checks)` declares them on a model in one line.
- `tagged_union(models, what)`: a choice of models on their `type:` key.
- `read_yaml(path)` and `check(model, data, ...)`: load a file (duplicate keys, bad
  bytes, bad YAML refused) and validate it, turning every problem into one line:

      config/x.yaml:14: gliders[0].mission.radius_m: must be > 0, got -5

`ConfigError` carries all the lines (its str is the lines joined by newlines).
"""
from __future__ import annotations

import errno
import math
import re
from dataclasses import dataclass, field
from datetime import date, datetime
from pathlib import Path
from typing import Annotated, Any, Callable, Iterable, Mapping, Sequence, Union

import yaml
from pydantic import (
    AllowInfNan, BaseModel, BeforeValidator, ConfigDict, Discriminator, PlainValidator, Strict, Tag,
    TypeAdapter, ValidationError, ValidationInfo, model_validator,
)
from pydantic_core import InitErrorDetails, PydanticCustomError, core_schema

from engine.errors import ConfigError
from engine.files import read_regular_file
from engine.utc import aware_utc

PROBLEM = "genios"  # the pydantic error type of the sentences raised by `problem()`

Loc = tuple[Union[str, int], ...]


# ---------------------------------------------------------------------------- the model base


class SchemaModel(BaseModel):
    """A mapping of settings: unknown keys are refused (a typo must not become a default)."""

    model_config = ConfigDict(extra="forbid", frozen=True, validate_default=True)


@dataclass(frozen=True)
class DocType:
    """How the generated key table (engine.config_docs) names a field type."""

    name: str


# ---------------------------------------------------------------------------- reporting from validators


def problem(message: str, at: Loc = ()) -> PydanticCustomError:
    """A pilot sentence about the value being validated, or about the key `at` below it."""
    return problems([(at, message)])


def problems(found: Iterable[tuple[Loc, str]]) -> PydanticCustomError:
    """Several sentences at once; raise it from a validator (each `(at, message)`)."""
    found = [(tuple(at), message) for at, message in found]
    return PydanticCustomError(PROBLEM, "{message}", {"message": "; ".join(m for _, m in found), "problems": found})


def cross_checks(data: Any, handler: Callable[[Any], Any], *checks: Callable[[Mapping], list[tuple[Loc, str]]]):
    """Run `handler(data)` (the model's own validation) and `checks` on the raw mapping.

    For a model_validator(mode="wrap"). The checks see the mapping as written (any
    value may be of the wrong type: check `isinstance` first) and return `(loc, message)`
    pairs; they run whether or not the fields are valid, so a pilot sees a duplicate
    glider name and a bad radius in the same report.
    """
    found: list[tuple[Loc, str]] = []
    if isinstance(data, Mapping):
        for check in checks:
            found.extend(check(data))
    try:
        model = handler(data)
    except ValidationError as exc:
        raise _with_more(exc, found) from None
    if found:
        raise _with_more(None, found)
    return model


def cross_checked(*checks: Callable[[Mapping], list[tuple[Loc, str]]]):
    """A model's wrap validator that runs `checks` beside its own validation (see `cross_checks`):
    `_names = cross_checked(unique_names("gliders"))` in the class body."""
    def validate(cls, data, handler):
        return cross_checks(data, handler, *checks)
    return model_validator(mode="wrap")(classmethod(validate))


def _with_more(exc: ValidationError | None, found: list[tuple[Loc, str]]) -> ValidationError:
    # A wrap validator may re-raise a ValidationError built from details; each error keeps
    # its type, loc and ctx, which is all translate() reads (pydantic prefixes the outer loc).
    details: list[InitErrorDetails] = []
    for err in exc.errors(include_url=False) if exc is not None else ():
        template = err["msg"].replace("{", "(").replace("}", ")")
        details.append(InitErrorDetails(type=PydanticCustomError(err["type"], template, err.get("ctx")),
                                        loc=err["loc"], input=err["input"]))
    for loc, message in found:
        details.append(InitErrorDetails(type=problem(message), loc=loc, input=None))
    return ValidationError.from_exception_data("configuration", details)


# ---------------------------------------------------------------------------- field types


@dataclass(frozen=True)
class NotEmpty:
    """List metadata: an empty list reads `no <what> configured` (the key table says "1 or more")."""

    what: str

    def __get_pydantic_core_schema__(self, source: Any, handler: Any) -> core_schema.CoreSchema:
        def not_empty(value: list) -> list:
            if not value:
                raise problem(f"no {self.what} configured")
            return value

        return core_schema.no_info_after_validator_function(not_empty, handler(source))


def describe(value: Any) -> str:
    """A value as the pilot wrote it, short."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "nothing"
    if isinstance(value, (datetime, date)):
        return value.isoformat()
    if isinstance(value, Mapping):
        text = "a mapping " + repr(dict(value))
    else:
        text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def show_number(x: float) -> str:
    return str(int(x)) if isinstance(x, float) and x.is_integer() and abs(x) < 1e15 else f"{x:g}"


Number = Annotated[float, Strict(), AllowInfNan(False), DocType("number")]
Whole = Annotated[int, Strict(), DocType("whole number")]
Flag = Annotated[bool, Strict(), DocType("true/false")]


def _text(value: Any) -> str:
    if not isinstance(value, str) or not value.strip():
        raise problem(f"expected text, got {describe(value)}")
    return value


Text = Annotated[str, PlainValidator(_text, json_schema_input_type=str), DocType("text")]


def _number(value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise problem(f"expected a number, got {describe(value)}")
    if not math.isfinite(value):
        raise problem(f"expected a finite number, got {describe(value)}")
    return float(value)


def _position(value: Any) -> tuple[float, float]:
    if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, (list, tuple)) or len(value) != 2:
        raise problem(f"expected [lat, lon] in decimal degrees, got {describe(value)}")
    found, out = [], []
    for i, (x, name, limit) in enumerate(zip(value, ("latitude", "longitude"), (90.0, 180.0))):
        try:
            x = _number(x)
        except PydanticCustomError as exc:
            found.append(((i,), exc.context["message"]))
            continue
        if abs(x) > limit:
            found.append(((i,), f"{name} must be within -{limit:g}..{limit:g}, got {show_number(x)}"))
        out.append(x)
    if found:
        raise problems(found)
    return out[0], out[1]


def _pair(value: Any, expected: str = "a list of two numbers [east, north]") -> tuple[float, float]:
    if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, (list, tuple)) or len(value) != 2:
        raise problem(f"expected {expected}, got {describe(value)}")
    found, out = [], []
    for i, x in enumerate(value):
        try:
            out.append(_number(x))
        except PydanticCustomError as exc:
            found.append(((i,), exc.context["message"]))
    if found:
        raise problems(found)
    return out[0], out[1]


DEEPEST_OCEAN_M = 11000.0


def _depth_band(value: Any) -> tuple[float, float]:
    """[top, bottom] in metres below the surface, 0 <= top <= bottom: the depths a glider flies between."""
    top, bottom = _pair(value, "[top, bottom] in metres below the surface")
    if not 0 <= top <= bottom <= DEEPEST_OCEAN_M:
        raise problem(f"[{top:g}, {bottom:g}]: expected 0 <= top <= bottom <= {DEEPEST_OCEAN_M:g} m")
    return top, bottom


def _polygon(value: Any) -> tuple[tuple[float, float], ...]:
    if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, (list, tuple)) or len(value) < 3:
        raise problem(f"expected a polygon: a list of at least three [lat, lon] vertices, got {describe(value)}")
    found, out = [], []
    for i, vertex in enumerate(value):
        try:
            out.append(_position(vertex))
        except PydanticCustomError as exc:
            found.extend(((i,) + tuple(at), message) for at, message in exc.context["problems"])
    if found:
        raise problems(found)
    _simple(out)
    return tuple(out)


def _simple(vertices: list[tuple[float, float]]) -> None:
    """A polygon is an area: three or more distinct vertices in order around it, no edge crossing another.

    A vertex repeated next to itself (a closing copy of the first, say) adds no edge and is passed over.
    """
    from engine.geo import self_crossing

    kept = [k for k in range(len(vertices)) if vertices[k] != vertices[k - 1]] or [0]
    if len(kept) < 3:
        raise problem(f"expected a polygon of at least three distinct vertices, got {len(kept)}")
    crossing = self_crossing([vertices[k] for k in kept])
    if crossing is not None:
        i, j = crossing

        def edge(e: int) -> str:
            return f"[{kept[e]}]-[{kept[(e + 1) % len(kept)]}]"

        raise problem(f"its edges {edge(i)} and {edge(j)} cross or touch: list the vertices in order around "
                      "the area, each once (a bow-tie or a figure eight is two areas, not one)")


Position = Annotated[tuple[float, float], PlainValidator(_position, json_schema_input_type=list), DocType("[lat, lon]")]
Pair = Annotated[tuple[float, float], PlainValidator(_pair, json_schema_input_type=list), DocType("[east, north]")]
DepthBand = Annotated[tuple[float, float], PlainValidator(_depth_band, json_schema_input_type=list),
                      DocType("[top, bottom]")]
Polygon = Annotated[tuple[tuple[float, float], ...], PlainValidator(_polygon, json_schema_input_type=list),
                    DocType("[[lat, lon], ...] (3 or more, in order round it)")]


def _config_path(value: Any, info: ValidationInfo) -> Path:
    """Relative paths are taken from the folder of the configuration file (context `base_dir`)."""
    if isinstance(value, Path):
        value = str(value)
    if not isinstance(value, str) or not value.strip():
        raise problem(f"expected a path (text), got {describe(value)}")
    path = Path(value).expanduser()
    if path.is_absolute():
        return path
    base = (info.context or {}).get("base_dir")
    return ((Path(base) if base is not None else Path.cwd()) / path).resolve()


ConfigPath = Annotated[Path, PlainValidator(_config_path, json_schema_input_type=str),
                       DocType("path (relative to the file)")]

_SAFE_NAME = re.compile(r"[A-Za-z0-9_-][A-Za-z0-9_.-]*")


def _glider_name(value: Any) -> str:
    """A glider name is a folder and a file name: plain, no path, nothing hidden."""
    if not isinstance(value, str) or not value:
        raise problem(f"expected the glider's name (text), got {describe(value)}")
    if not _SAFE_NAME.fullmatch(value) or ".." in value or len(value) > 64:
        raise problem(f"{value!r} is not a plain name (1..64 letters, digits, _ . -; not starting with '.'; "
                      "no '/' or '..'): it names folders and files")
    return value


GliderName = Annotated[str, PlainValidator(_glider_name, json_schema_input_type=str), DocType("name")]


def _aware(value: datetime) -> datetime:
    try:
        return aware_utc(value)
    except ValueError as exc:
        raise problem(str(exc)) from None


def _parse_time(value: Any, what: str) -> datetime:
    if isinstance(value, str):
        try:
            value = datetime.fromisoformat(value.strip().replace("Z", "+00:00"))
        except ValueError:
            raise problem(f"expected {what}, got {describe(value)}") from None
    if isinstance(value, datetime):
        return _aware(value)
    if isinstance(value, date):
        raise problem(f"{value.isoformat()} is a date: give the time too, e.g. {value.isoformat()}T00:00:00Z")
    raise problem(f"expected {what}, got {describe(value)}")


def _epoch(value: Any) -> float:
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return _number(value)
    return _parse_time(value, "POSIX seconds or an ISO-8601 time like 2023-03-01T00:00:00Z").timestamp()


def _utc_time(value: Any) -> datetime:
    return _parse_time(value, "an ISO-8601 time such as 2023-03-10T00:00:00Z")


Epoch = Annotated[float, PlainValidator(_epoch, json_schema_input_type=Union[float, str]),
                  DocType("time (ISO-8601 with zone, or POSIX s)")]
UtcTime = Annotated[datetime, PlainValidator(_utc_time, json_schema_input_type=str),
                    DocType("time (ISO-8601 with zone)")]


# ---------------------------------------------------------------------------- a choice of models on `type:`


def tagged_union(models: Sequence[type[SchemaModel]], what: str):
    """The annotated type of "one of these models, chosen by the mapping's `type:`".

    Each model has `type: Literal["name"]`. A mapping without a known type gets one
    sentence at its `type` key instead of one error per candidate model.
    """
    names = tuple(_type_name(m) for m in models)

    def choose(value: Any) -> Any:
        if not isinstance(value, Mapping):
            raise problem(f"expected a mapping with a 'type', got {describe(value)}")
        if "type" not in value:
            raise problem(f"missing (one of: {', '.join(names)})", at=("type",))
        kind = value["type"]
        if not isinstance(kind, str) or kind not in names:
            raise problem(f"unknown {what} type {describe(kind)} (expected one of: {', '.join(names)})", at=("type",))
        return value

    members = tuple(Annotated[m, Tag(n)] for m, n in zip(models, names))
    return Annotated[Annotated[Union[members], Discriminator(lambda v: v.get("type") if isinstance(v, Mapping) else None)],
                     BeforeValidator(choose), DocType(what)]


def _type_name(model: type[SchemaModel]) -> str:
    (name,) = model.model_fields["type"].annotation.__args__
    return name


# ---------------------------------------------------------------------------- reading the file


@dataclass
class YamlDocument:
    """A configuration file's data, the line of every key, and the keys given twice."""

    path: str
    data: Any
    lines: dict[Loc, int] = field(default_factory=dict)         # key path -> 1-based line of the key
    duplicates: list[tuple[Loc, int, int]] = field(default_factory=list)  # (path, first line, second line)

    def line_of(self, loc: Loc) -> int | None:
        """The line of `loc`, or of its nearest ancestor in the file (a missing key: its section)."""
        for n in range(len(loc), -1, -1):
            if loc[:n] in self.lines:
                return self.lines[loc[:n]]
        return None


# What a configuration may be, checked while the file is read, before anything is built from it:
# a hand-written file is a few kilobytes, a few hundred values, a dozen levels deep. Without
# these a seven-line file of aliases (each repeating the one before nine times) expands to
# millions of values (a minute and gigabytes), and ten thousand nested brackets exhaust the
# interpreter's stack.
MAX_CONFIG_BYTES = 1_000_000    # the file
MAX_VALUES = 50_000             # keys and values, each alias counting everything it repeats
MAX_DEPTH = 32                  # lists and mappings inside one another


class _Refused(yaml.YAMLError):
    """A file that is YAML but not a configuration: one sentence, at the mark where it was seen."""

    def __init__(self, message: str, mark):
        super().__init__(message)
        self.message, self.mark = message, mark


class _BoundedLoader(yaml.SafeLoader):
    """PyYAML's safe loader, counting as it composes: depth, values (aliases expanded), merge keys.

    Every limit is checked on the node graph, before a Python object is constructed,
    so a refused file costs only the reading of its text up to the point refused.
    """

    def __init__(self, stream):
        super().__init__(stream)
        self._depth = 0
        self._values = 0
        self._sizes: dict[int, int] = {}     # id(node) -> the values it holds, once composed

    def fetch_flow_collection_start(self, TokenClass):  # noqa: N803 (PyYAML's name)
        # '[' and '{' are counted as they are scanned: the scanner looks far ahead over
        # brackets that may open a key, so waiting for the composer would read them all.
        if self.flow_level >= MAX_DEPTH:
            raise self._too_deep(self.get_mark())
        super().fetch_flow_collection_start(TokenClass)

    @staticmethod
    def _too_deep(mark) -> "_Refused":
        return _Refused(f"lists and mappings nested more than {MAX_DEPTH} deep: a configuration never is "
                        "(the rest is not read)", mark)

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            node = self.anchors.get(event.anchor)
            if node is not None:            # an undefined alias is PyYAML's own error
                size = self._sizes.get(id(node))
                if size is None:
                    raise _Refused(f"the alias *{event.anchor} is inside the {_kind(node)} it names "
                                   f"(&{event.anchor}, line {node.start_mark.line + 1}): a configuration cannot "
                                   "contain itself", event.start_mark)
                self._count(size, event.start_mark, f"the alias *{event.anchor} repeats {size} values, taking")
            return super().compose_node(parent, index)
        event = self.peek_event()
        collection = isinstance(event, (yaml.SequenceStartEvent, yaml.MappingStartEvent))
        if collection:
            self._depth += 1
            if self._depth > MAX_DEPTH:
                raise self._too_deep(event.start_mark)
        before = self._values
        self._count(1, event.start_mark, None)
        node = super().compose_node(parent, index)
        self._sizes[id(node)] = self._values - before
        if collection:
            self._depth -= 1
        return node

    def compose_mapping_node(self, anchor):
        node = super().compose_mapping_node(anchor)
        for key, _ in node.value:
            if key.tag == "tag:yaml.org,2002:merge":
                raise _Refused("'<<' (a YAML merge key) is refused: it hides which line sets a setting; write "
                               "the settings out (an anchor and alias may share a whole section)", key.start_mark)
        return node

    def _count(self, n: int, mark, what: str | None) -> None:
        self._values += n
        if self._values > MAX_VALUES:
            raise _Refused(f"{what or 'this value takes'} the file past {MAX_VALUES} keys and values (an alias "
                           "counting all it repeats): a configuration never is this large", mark)

    def construct_object(self, node, deep=False):
        """A value Python cannot make (a 30 February, an integer of 5000 digits, `!!timestamp x`) is a YAML
        error at its line, like any other."""
        try:
            return super().construct_object(node, deep)
        except yaml.YAMLError:
            raise
        except Exception as exc:  # noqa: BLE001 - PyYAML's constructors raise what their parsing raises
            what = describe(node.value) if isinstance(node.value, str) else f"this {_kind(node)}"
            why = f": {exc}" if isinstance(exc, (ValueError, OverflowError)) else ""
            raise yaml.constructor.ConstructorError(
                None, None, f"cannot read {what} as {node.tag.replace('tag:yaml.org,2002:', '!!')}{why}",
                node.start_mark) from None


def _kind(node: yaml.Node) -> str:
    return "list" if isinstance(node, yaml.SequenceNode) else "mapping"


def read_yaml(path: Path | str) -> YamlDocument:
    """Read a YAML file; anything that is not YAML text is ConfigError, one line naming the file.

    The file is bounded before anything is built from it (MAX_CONFIG_BYTES, MAX_VALUES,
    MAX_DEPTH), and merge keys (`<<`) are refused: each setting is on a line of its own.
    """
    source = str(path)
    try:
        raw = read_regular_file(path, limit_bytes=MAX_CONFIG_BYTES)
    except OSError as exc:
        if exc.errno == errno.EFBIG:
            raise ConfigError(f"{source}: larger than {MAX_CONFIG_BYTES / 1e6:g} MB: a configuration never is "
                              "(refused unread)") from None
        raise ConfigError(f"{source}: cannot read the configuration: {exc.strerror or exc}") from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise ConfigError(f"{source}:{line}: not UTF-8 text (byte 0x{raw[exc.start]:02x}): "
                          "save the file as UTF-8") from None
    loader = None
    try:
        loader = _BoundedLoader(text)
        node = loader.get_single_node()
        duplicates = _duplicate_keys(node, ()) if node is not None else []
        data = loader.construct_document(node) if node is not None else None
    except _Refused as exc:
        raise ConfigError(f"{source}:{exc.mark.line + 1}: {exc.message}") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
        if mark is None and getattr(exc, "position", None) is not None:  # a ReaderError: a bad character
            line = text.count("\n", 0, exc.position) + 1
        else:
            line = mark.line + 1 if mark is not None else None
        where = f"{source}:{line}" if line is not None else source
        problem_text = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        if isinstance(exc, yaml.reader.ReaderError):
            code = exc.character if isinstance(exc.character, int) else ord(exc.character)
            problem_text = f"character #x{code:04x} is not allowed in YAML text"
        raise ConfigError(f"{where}: not valid YAML: {problem_text}") from None
    finally:
        if loader is not None:
            loader.dispose()
    if data is None:
        data = {}
    if not isinstance(data, dict):
        kind = "a list" if isinstance(data, list) else f"the value {describe(data)}"
        raise ConfigError(f"{source}:{node.start_mark.line + 1}: the configuration must be a mapping of "
                          f"settings (key: value lines), not {kind}")
    doc = YamlDocument(source, data, duplicates=duplicates)
    if node is not None:
        _key_lines(node, (), doc.lines, set())
    return doc


def _duplicate_keys(node: yaml.Node, loc: Loc) -> list[tuple[Loc, int, int]]:
    """Keys given twice in one mapping (YAML would silently keep the last)."""
    found: list[tuple[Loc, int, int]] = []
    stack = [(node, loc)]
    seen_nodes: set[int] = set()
    while stack:
        node, loc = stack.pop()
        if id(node) in seen_nodes:  # an alias: already checked where its anchor is
            continue
        seen_nodes.add(id(node))
        if isinstance(node, yaml.MappingNode):
            first: dict[tuple[str, str], int] = {}
            for key, value in node.value:
                if isinstance(key, yaml.ScalarNode) and key.tag != "tag:yaml.org,2002:merge":
                    ident = (key.tag, key.value)
                    line = key.start_mark.line + 1
                    if ident in first:
                        found.append((loc + (key.value,), first[ident], line))
                    else:
                        first[ident] = line
                    stack.append((value, loc + (key.value,)))
        elif isinstance(node, yaml.SequenceNode):
            stack.extend((item, loc + (i,)) for i, item in enumerate(node.value))
    return sorted(found, key=lambda d: d[2])


def _key_lines(node: yaml.Node, loc: Loc, out: dict[Loc, int], active: set[int]) -> None:
    if id(node) in active:  # a recursive alias
        return
    out.setdefault(loc, node.start_mark.line + 1)
    active.add(id(node))
    if isinstance(node, yaml.MappingNode):
        for key, value in node.value:
            if isinstance(key, yaml.ScalarNode):
                out[loc + (key.value,)] = key.start_mark.line + 1
                _key_lines(value, loc + (key.value,), out, active)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            out[loc + (i,)] = item.start_mark.line + 1
            _key_lines(item, loc + (i,), out, active)
    active.discard(id(node))


# ---------------------------------------------------------------------------- validating and reporting


@dataclass(frozen=True)
class Problem:
    line: int | None
    path: str
    message: str


def check(schema: Any, data: Any, *, doc: YamlDocument | None = None, source: str = "",
          at: Loc = (), where: str | None = None, context: dict | None = None) -> Any:
    """Validate `data` (found at `at` in `doc`) against a model or annotated type.

    Returns the validated value, or raises ConfigError listing every problem, one line
    each, in file order: `source:line: path: message` (the line when `doc` is given,
    the source when known). `where` replaces the displayed path prefix of `at`.
    """
    adapter = schema if isinstance(schema, TypeAdapter) else _adapter(schema)
    found: list[Problem] = []
    if doc is not None:
        source = source or doc.path
        for loc, first, second in doc.duplicates:
            if loc[:len(at)] == at:
                found.append(Problem(second, format_loc(loc), f"given twice, on lines {first} and {second} "
                                                              "(YAML would silently keep the last): keep one"))
    value = None
    try:
        value = adapter.validate_python(data, context=context)
    except ValidationError as exc:
        found.extend(translate(exc, data, doc=doc, at=at, where=where))
    if found:
        found.sort(key=lambda p: (p.line is None, p.line or 0))
        raise ConfigError("\n".join(format_problem(source, p) for p in found))
    return value


_ADAPTERS: dict[Any, TypeAdapter] = {}


def _adapter(schema: Any) -> TypeAdapter:
    key = id(schema)
    if key not in _ADAPTERS:
        _ADAPTERS[key] = TypeAdapter(schema)
    return _ADAPTERS[key]


def format_problem(source: str, p: Problem) -> str:
    head = f"{source}:{p.line}" if source and p.line is not None else source
    parts = [x for x in (head, p.path) if x]
    return ": ".join(parts + [p.message])


_PLAIN_KEY = re.compile(r"[A-Za-z0-9_-]+")


def format_loc(loc: Loc, where: str | None = None) -> str:
    """('gliders', 0, 'mission', 'radius_m') -> 'gliders[0].mission.radius_m'.

    A key that is not a plain word (' ', '', 'a.b', a number as a key) is quoted, so it can be seen.
    """
    text = where or ""
    for part in loc:
        if isinstance(part, int) and not isinstance(part, bool):
            text += f"[{part}]"
        else:
            name = part if isinstance(part, str) and _PLAIN_KEY.fullmatch(part) else repr(part)
            text += f".{name}" if text else name
    return text


def translate(exc: ValidationError, data: Any, *, doc: YamlDocument | None = None, at: Loc = (),
              where: str | None = None) -> list[Problem]:
    """pydantic's errors as pilot sentences, each with the path as written in the file."""
    out: list[Problem] = []
    for err in exc.errors(include_url=False):
        loc = _data_loc(data, err["loc"])
        if err["type"] == PROBLEM:
            items = err["ctx"]["problems"]
        else:
            items = [((), _sentence(err))]
        for sub, message in items:
            full = loc + tuple(sub)
            line = doc.line_of(at + full) if doc is not None else None
            out.append(Problem(line, format_loc(full, where) if where is not None else format_loc(at + full), message))
    return out


def _data_loc(data: Any, loc: Loc) -> Loc:
    """pydantic's loc without the union tags it inserts (`flow.tide.major_mps` -> `flow.major_mps`)."""
    out: list[Union[str, int]] = []
    current, tag_done = data, False
    for part in loc:
        if isinstance(current, Mapping) and not tag_done and isinstance(part, str) and current.get("type") == part:
            tag_done = True
            continue
        out.append(part)
        tag_done = False
        if isinstance(current, Mapping):
            current = current.get(part)
        elif isinstance(current, (list, tuple)) and isinstance(part, int) and 0 <= part < len(current):
            current = current[part]
        else:
            current = None
    return tuple(out)


_EXPECTED = {
    "float_type": "expected a number", "float_parsing": "expected a number",
    "int_type": "expected a whole number", "int_parsing": "expected a whole number",
    "int_from_float": "expected a whole number",
    "bool_type": "expected true or false", "bool_parsing": "expected true or false",
    "string_type": "expected text",
    "list_type": "expected a list", "tuple_type": "expected a list", "set_type": "expected a list",
    "dict_type": "expected a mapping of settings", "model_type": "expected a mapping of settings",
    "model_attributes_type": "expected a mapping of settings", "dataclass_type": "expected a mapping of settings",
    "finite_number": "expected a finite number",
}
_BOUNDS = {"greater_than": ("gt", ">"), "greater_than_equal": ("ge", ">="),
           "less_than": ("lt", "<"), "less_than_equal": ("le", "<=")}


def _sentence(err: dict) -> str:
    kind, ctx, value = err["type"], err.get("ctx") or {}, err.get("input")
    got = describe(value)
    if kind == "missing":
        return "missing (required)"
    if kind == "extra_forbidden":
        return "unknown setting (a typo?)"
    if kind in _EXPECTED:
        return f"{_EXPECTED[kind]}, got {got}"
    if kind in _BOUNDS:
        key, sign = _BOUNDS[kind]
        bound = ctx.get(key)
        bound = show_number(float(bound)) if isinstance(bound, (int, float)) else bound
        return f"must be {sign} {bound}, got {got}"
    if kind in ("literal_error", "enum"):
        choices = re.findall(r"'([^']*)'", str(ctx.get("expected", "")))
        return f"must be one of {', '.join(choices)}, got {got}"
    if kind == "too_short":
        n = ctx.get("min_length")
        return f"needs at least {n} item{'s' if n != 1 else ''}, got {ctx.get('actual_length')}"
    if kind == "too_long":
        n = ctx.get("max_length")
        return f"takes at most {n} item{'s' if n != 1 else ''}, got {ctx.get('actual_length')}"
    if kind in ("value_error", "assertion_error"):
        return str(ctx.get("error", err["msg"]))
    message = err["msg"]
    return f"{message[:1].lower()}{message[1:]}, got {got}"


def unique_names(list_key: str) -> Callable[[Mapping], list[tuple[Loc, str]]]:
    """A cross check: no two items of the list `list_key` share a `name`."""

    def check_names(data: Mapping) -> list[tuple[Loc, str]]:
        items = data.get(list_key)
        if not isinstance(items, list):
            return []
        first: dict[str, int] = {}
        found = []
        for i, item in enumerate(items):
            name = item.get("name") if isinstance(item, Mapping) else None
            if not isinstance(name, str):
                continue
            if name in first:
                found.append(((list_key, i, "name"),
                              f"glider {name!r} is configured more than once (also {list_key}[{first[name]}])"))
            else:
                first[name] = i
        return found

    return check_names


def field_defaults(model: type[BaseModel]) -> dict[str, Any]:
    """Each field's default (fields without one left out): a runtime record takes its defaults from here, so
    they are written once, on the section."""
    return {name: f.get_default(call_default_factory=True) for name, f in model.model_fields.items()
            if not f.is_required()}


def check_record(model: type[BaseModel], values: Mapping[str, Any], what: str) -> None:
    """Hold a runtime record built in code to its section's bounds: ValueError naming the first key broken.

    The ranges stay written once, on the section's fields, though the record is not read from a file.
    """
    try:
        model.model_validate(dict(values))
    except ValidationError as e:
        first = e.errors()[0]
        key = ".".join(str(part) for part in first["loc"])
        raise ValueError(f"{what} {key}: {first['msg']}, got {first.get('input')!r}") from None
