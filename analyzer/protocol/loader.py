"""Loading `rules/rapidplan-2.4.yaml` and `rules/catalog.yaml` into a typed, validated `ApiSpec`.

How this works: `load_spec()` reads both files once (cached per
directory and overlay), applies a site's rules overlay to the raw tree when one is given
(analyzer.protocol.overlay), checks every key it uses and builds the frozen dataclasses of
analyzer.protocol.spec. A malformed file raises `SpecError` whose message is one line naming the file and the key
path (`rules/rapidplan-2.4.yaml: commands.Move.args[2].range: expected [min, max]`). The layout is documented in
docs/rules.md. The files ship inside the wheel as `analyzer._rules`; a checkout reads `rules/` directly.
"""

from __future__ import annotations

import dataclasses
import functools
import re
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from analyzer.protocol.messages import ReplyKind
from analyzer.protocol.rules_cache import load_yaml  # libyaml's C loader, parsed once per file content
from analyzer.protocol.spec import (
    ApiSpec,
    ArgSpec,
    ArgType,
    Catalog,
    Combination,
    CommandSpec,
    Confidence,
    ErrorCode,
    Example,
    Fact,
    Formation,
    ReplySpec,
    Responsibility,
    RuleMeta,
    Severity,
    SpecError,
)

API_FILE = "rapidplan-2.4.yaml"
CATALOG_FILE = "catalog.yaml"


class _Reader:
    """Typed access to a parsed YAML tree with error messages naming file and key path."""

    def __init__(self, filename: str) -> None:
        self.filename = filename

    def fail(self, path: str, message: str) -> SpecError:
        return SpecError(f"{self.filename}: {path}: {message}")

    def mapping(self, value: object, path: str) -> dict[str, Any]:
        if not isinstance(value, dict):
            raise self.fail(path, f"expected a mapping, got {type(value).__name__}")
        return value

    def seq(self, value: object, path: str) -> list[Any]:
        if not isinstance(value, list):
            raise self.fail(path, f"expected a list, got {type(value).__name__}")
        return value

    def req(self, m: dict[str, Any], key: str, path: str) -> Any:
        if key not in m:
            raise self.fail(f"{path}.{key}" if path else key, "missing")
        return m[key]

    def string(self, value: object, path: str) -> str:
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return str(value)
        if not isinstance(value, str):
            raise self.fail(path, f"expected a string, got {type(value).__name__}")
        return value

    def conf(self, m: dict[str, Any], path: str, default: Confidence | None = None) -> Confidence:
        if "confidence" not in m:
            if default is not None:
                return default
            raise self.fail(f"{path}.confidence", "missing")
        return Confidence.parse(m["confidence"], f"{self.filename}: {path}.confidence")

    def fact(self, value: object, path: str, default_conf: Confidence | None = None) -> Fact[Any]:
        """A `{value:, confidence:}` mapping (or a bare value when a default confidence applies)."""
        if isinstance(value, dict) and "value" in value:
            return Fact(
                value["value"],
                self.conf(value, path, default_conf),
                _opt_str(value.get("source")),
                _opt_str(value.get("note")),
            )
        if default_conf is None:
            raise self.fail(path, "expected {value: ..., confidence: ...}")
        return Fact(value, default_conf)


def _opt_str(v: object) -> str | None:
    return None if v is None else str(v)


def _bool_fact(r: _Reader, raw: dict[str, Any], key: str, path: str, default: bool) -> Fact[bool]:
    if key not in raw or raw[key] is None:
        return Fact(default, Confidence.ASSUMED, note="not stated in rules/; default")
    f = r.fact(raw[key], f"{path}.{key}")
    if f.value is None:
        return Fact(default, f.confidence, f.source, f.note)
    if not isinstance(f.value, bool):
        raise r.fail(f"{path}.{key}.value", "expected true or false")
    return f


def _names_fact(r: _Reader, raw: dict[str, Any], key: str, path: str) -> Fact[frozenset[str]]:
    if key not in raw or raw[key] is None:
        return Fact(frozenset(), Confidence.ASSUMED)
    f = r.fact(raw[key], f"{path}.{key}")
    vals = f.value or []
    if not isinstance(vals, list):
        raise r.fail(f"{path}.{key}.value", "expected a list")
    return Fact(frozenset(str(v) for v in vals), f.confidence, f.source, f.note)


_FIELD_CONF = ("range", "default", "allowed", "type", "required", "units", "length", "max_items")


def _arg(r: _Reader, raw: object, path: str, parent_conf: Confidence | None) -> ArgSpec:
    m = r.mapping(raw, path)
    key = r.string(r.req(m, "key", path), f"{path}.key")
    type_text = r.string(r.req(m, "type", path), f"{path}.type")
    try:
        arg_type = ArgType(type_text)
    except ValueError:
        names = "|".join(t.value for t in ArgType)
        raise r.fail(f"{path}.type", f"{type_text!r} is not one of {names}") from None
    conf = r.conf(m, path, parent_conf)
    field_conf = {
        f: Confidence.parse(m[f"{f}_confidence"], f"{r.filename}: {path}.{f}_confidence")
        for f in _FIELD_CONF
        if f"{f}_confidence" in m
    }
    rng: tuple[float | None, float | None] | None = None
    if m.get("range") is not None:
        rv = m["range"]
        if not (isinstance(rv, list) and len(rv) == 2 and all(x is None or _is_num(x) for x in rv)):
            raise r.fail(f"{path}.range", "expected [min, max] (numbers or null)")
        rng = (None if rv[0] is None else float(rv[0]), None if rv[1] is None else float(rv[1]))
    allowed: tuple[str, ...] | None = None
    if m.get("allowed") is not None:
        allowed = tuple(str(x) for x in r.seq(m["allowed"], f"{path}.allowed"))
    aliases: dict[str, str] = {}
    if m.get("aliases") is not None:
        am = r.mapping(m["aliases"], f"{path}.aliases")
        aliases = {str(k).lower(): str(v) for k, v in am.items()}
    if arg_type is ArgType.ENUM and not allowed:
        raise r.fail(f"{path}.allowed", "an enum needs a list of allowed values")
    length = m.get("length")
    if length is not None and not isinstance(length, int):
        length = None  # e.g. `joints`: depends on the robot, checked by the cell model
    sub: tuple[ArgSpec, ...] = ()
    if m.get("args"):
        sub = tuple(
            _arg(r, a, f"{path}.args[{i}]", conf) for i, a in enumerate(r.seq(m["args"], f"{path}.args"))
        )
    required = m.get("required")
    max_items = m.get("max_items")
    if max_items is not None and not (isinstance(max_items, int) and not isinstance(max_items, bool)):
        raise r.fail(f"{path}.max_items", "expected an integer")
    accepted = m.get("accepted") or []
    if not isinstance(accepted, list):
        raise r.fail(f"{path}.accepted", "expected a list of values")
    segment_of = _opt_str(m.get("segment_of"))
    if arg_type is ArgType.SEGMENTS and segment_of is None:
        raise r.fail(f"{path}.segment_of", "a segments argument names the command a segment is validated as")
    return ArgSpec(
        key=key,
        type=arg_type,
        required=bool(required),
        confidence=conf,
        default=m.get("default"),
        allowed=allowed,
        aliases=aliases,
        range=rng,
        units=_opt_str(m.get("units")),
        length=length,
        args=sub,
        field_confidence=field_conf,
        note=_opt_str(m.get("note") or m.get("notes")),
        segment_of=segment_of,
        segment_without=tuple(str(k) for k in (m.get("segment_without") or ())),
        segment_optional=tuple(str(k) for k in (m.get("segment_optional") or ())),
        max_items=max_items,
        accepted=frozenset("" if v is None else str(v).lower() if isinstance(v, bool) else str(v) for v in accepted),
    )


def _is_num(x: object) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def _replies(r: _Reader, raw: object, path: str) -> dict[ReplyKind, ReplySpec]:
    if raw is None:
        return {}
    m = r.mapping(raw, path)
    out: dict[ReplyKind, ReplySpec] = {}
    for kind_text, spec in m.items():
        try:
            kind = ReplyKind(kind_text)
        except ValueError:
            raise r.fail(f"{path}.{kind_text}", "expected Response, Feedback or DelayedResponse") from None
        if spec is None:
            continue
        sm = r.mapping(spec, f"{path}.{kind_text}")
        out[kind] = ReplySpec(
            tuple(str(k) for k in (sm.get("yaml_keys") or [])),
            tuple(str(k) for k in (sm.get("csv_fields") or [])),
            r.conf(sm, f"{path}.{kind_text}", Confidence.ASSUMED),
        )
    return out


def _command(r: _Reader, name: str, raw: object) -> CommandSpec:
    path = f"commands.{name}"
    m = r.mapping(raw, path)
    args = tuple(
        _arg(r, a, f"{path}.args[{i}]", None) for i, a in enumerate(r.seq(m.get("args") or [], f"{path}.args"))
    )
    one_of = None
    if m.get("one_of") is not None:
        f = r.fact(m["one_of"], f"{path}.one_of")
        groups = r.seq(f.value, f"{path}.one_of.value")
        one_of = Fact(
            tuple(tuple(str(k) for k in r.seq(g, f"{path}.one_of.value[{i}]")) for i, g in enumerate(groups)),
            f.confidence,
            f.source,
            f.note,
        )
    unsupported = []
    for i, c in enumerate(r.seq(m.get("unsupported_combinations") or [], f"{path}.unsupported_combinations")):
        cp = f"{path}.unsupported_combinations[{i}]"
        cm = r.mapping(c, cp)
        unsupported.append(
            Combination(
                tuple(str(k) for k in r.seq(cm.get("keys") or [], f"{cp}.keys")),
                {str(k): str(v) for k, v in r.mapping(cm.get("values") or {}, f"{cp}.values").items()},
                r.conf(cm, cp),
                _opt_str(cm.get("note")),
            )
        )
    examples = []
    for i, e in enumerate(r.seq(m.get("examples") or [], f"{path}.examples")):
        ep = f"{path}.examples[{i}]"
        em = r.mapping(e, ep)
        valid = em.get("valid")
        examples.append(
            Example(
                r.string(r.req(em, "kind", ep), f"{ep}.kind"),
                r.string(r.req(em, "text", ep), f"{ep}.text"),
                None if valid is None else bool(valid),
                _opt_str(em.get("violation")),
            )
        )
    replaced = m.get("replaced_by")
    if isinstance(replaced, dict):
        replaced = replaced.get("value")
    args_complete = _bool_fact(r, m, "args_complete", path, True)
    slow: Fact[float] | None = None
    if m.get("slow_response_s") is not None:
        sf = r.fact(m["slow_response_s"], f"{path}.slow_response_s")
        if not _is_num(sf.value):
            raise r.fail(f"{path}.slow_response_s.value", "expected a number of seconds")
        slow = Fact(float(sf.value), sf.confidence, sf.source, sf.note)
    return CommandSpec(
        name=name,
        section=r.string(m.get("section", ""), f"{path}.section"),
        group=r.string(m.get("group", ""), f"{path}.group"),
        args=args,
        seq=_bool_fact(r, m, "seq", path, False),
        feedback=_bool_fact(r, m, "feedback", path, False),
        replies=_replies(r, m.get("replies"), f"{path}.replies"),
        modes=_names_fact(r, m, "modes", path),
        requires=_names_fact(r, m, "requires", path),
        persisted=_bool_fact(r, m, "persisted", path, False),
        deprecated=_bool_fact(r, m, "deprecated", path, False),
        replaced_by=_opt_str(replaced),
        since=_opt_str(m.get("since")),
        one_of=one_of,
        unsupported=tuple(unsupported),
        examples=tuple(examples),
        notes=_opt_str(m.get("notes") or m.get("note")),
        args_complete=args_complete,
        slow_response_s=slow,
        only_in=_opt_str(m.get("only_in")),
        _by_key={a.key: a for a in args},
    )


def _formation(r: _Reader, raw: object) -> Formation:
    m = r.mapping(raw, "formation")
    mrb = r.fact(r.req(m, "max_request_bytes", "formation"), "formation.max_request_bytes")
    if not isinstance(mrb.value, int):
        raise r.fail("formation.max_request_bytes.value", "expected an integer")
    sp = r.fact(r.req(m, "string_pattern", "formation"), "formation.string_pattern")
    try:
        pattern = re.compile(str(sp.value))
    except re.error as exc:
        raise r.fail("formation.string_pattern.value", f"not a regular expression ({exc})") from None
    b: dict[Any, Any] = r.mapping(r.req(m, "booleans", "formation"), "formation.booleans")
    true_vals = b.get("true", b.get(True))  # YAML reads an unquoted `true:` key as a boolean
    false_vals = b.get("false", b.get(False))
    if not isinstance(true_vals, list) or not isinstance(false_vals, list):
        raise r.fail("formation.booleans", "expected lists under true and false")
    nl = r.fact(r.req(m, "null_like", "formation"), "formation.null_like")
    rt = r.fact(m.get("request_types", {"value": ["Command"], "confidence": "documented"}), "formation.request_types")
    return Formation(
        Fact(int(mrb.value), mrb.confidence, mrb.source, mrb.note),
        Fact(pattern, sp.confidence, sp.source, sp.note),
        frozenset(str(v).lower() for v in true_vals),  # compared lower-cased: section 3.2.2 says case-insensitive
        frozenset(str(v).lower() for v in false_vals),
        r.conf(b, "formation.booleans"),
        Fact(frozenset("" if v is None else str(v) for v in (nl.value or [])), nl.confidence, nl.source, nl.note),
        Fact(tuple(str(v) for v in (rt.value or [])), rt.confidence),
    )


def _responsibilities(r: _Reader, m: dict[str, Any]) -> tuple[dict[str, Responsibility], dict[str, str]]:
    """The `responsibilities` block and the family defaults (`families: {RP1: client}`)."""
    out: dict[str, Responsibility] = {}
    for name, v in r.mapping(m.get("responsibilities") or {}, "responsibilities").items():
        p = f"responsibilities.{name}"
        vm = r.mapping(v, p)
        out[str(name)] = Responsibility(str(name), r.string(r.req(vm, "label", p), f"{p}.label"),
                                        r.string(vm.get("text", ""), f"{p}.text"))
    families: dict[str, str] = {}
    for fam, who in r.mapping(m.get("families") or {}, "families").items():
        if not re.fullmatch(r"RP\d", str(fam)):
            raise r.fail(f"families.{fam}", "a family is RPn (the code's first digit)")
        if str(who) not in out:
            raise r.fail(f"families.{fam}", f"{who!r} is not one of responsibilities: {', '.join(out)}")
        families[str(fam)] = str(who)
    return out, families


def _catalog(raw: object, filename: str) -> Catalog:
    r = _Reader(filename)
    m = r.mapping(raw, "(top)")
    responsibilities, families = _responsibilities(r, m)
    rules = []
    for i, e in enumerate(r.seq(r.req(m, "rules", ""), "rules")):
        p = f"rules[{i}]"
        em = r.mapping(e, p)
        code = r.string(r.req(em, "code", p), f"{p}.code")
        if not re.fullmatch(r"RP\d{3}", code):
            raise r.fail(f"{p}.code", f"{code!r} is not RPnnn")
        rules.append(
            RuleMeta(
                code=code,
                symbol=r.string(r.req(em, "symbol", p), f"{p}.symbol"),
                severity=Severity.parse(r.req(em, "severity", p), f"{filename}: {p}.severity"),
                rationale=r.string(r.req(em, "rationale", p), f"{p}.rationale"),
                section=r.string(em.get("section", ""), f"{p}.section"),
                live=bool(em.get("live", False)),
                bad=em.get("bad"),
                good=em.get("good"),
                cell=r.string(em["cell"], f"{p}.cell") if em.get("cell") is not None else None,
                responsibility=_rule_responsibility(r, em, p, code, responsibilities, families),
            )
        )
    by_code = {x.code: x for x in rules}
    by_symbol = {x.symbol: x for x in rules}
    if len(by_code) != len(rules) or len(by_symbol) != len(rules):
        raise r.fail("rules", "duplicate code or symbol")
    return Catalog(tuple(rules), by_code, by_symbol, responsibilities)


def _rule_responsibility(r: _Reader, em: dict[str, Any], path: str, code: str,
                         known: Mapping[str, Responsibility], families: Mapping[str, str]) -> str:
    who = em.get("responsibility")
    if who is None:
        if not known:  # a catalog without a responsibilities block: everything is the client's
            return "client"
        who = families.get(code[:3])
        if who is None:
            raise r.fail(f"{path}.responsibility", f"missing, and families has no {code[:3]}")
    if known and str(who) not in known:
        raise r.fail(f"{path}.responsibility", f"{who!r} is not one of responsibilities: {', '.join(known)}")
    return str(who)


def _read_yaml(path: Path) -> object:
    try:
        return load_yaml(path)
    except OSError as exc:
        raise SpecError(f"{path}: cannot read ({exc.strerror})") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" line {mark.line + 1}" if mark is not None else ""
        raise SpecError(f"{path}:{where} not valid YAML ({getattr(exc, 'problem', exc)})") from None


def default_rules_dir() -> Path:
    """`rules/` of the checkout when running from one, else the copy packaged in the wheel."""
    import analyzer  # the package's own file (never compiled): a compiled module's __file__ is the shared library

    package = Path(analyzer.__file__).resolve().parent
    checkout = package.parent / "rules"
    if (checkout / API_FILE).is_file():
        return checkout
    # Installed: the wheel puts rules/ at analyzer/_rules. It is data, not a package (no __init__.py), so
    # importlib.resources would hand back a MultiplexedPath; the package's own location is the plain path.
    installed = package / "_rules"
    if (installed / API_FILE).is_file():
        return installed
    return Path(str(resources.files("analyzer") / "_rules"))


def build_spec(api_raw: object, catalog_raw: object, source_dir: Path, api_name: str, catalog_name: str) -> ApiSpec:
    r = _Reader(api_name)
    m = r.mapping(api_raw, "(top)")
    meta = r.mapping(m.get("meta") or {}, "meta")
    commands_raw = r.mapping(r.req(m, "commands", ""), "commands")
    commands = {str(name): _command(r, str(name), c) for name, c in commands_raw.items()}
    for name, c in commands.items():
        for i, a in enumerate(c.args):
            if a.segment_of is not None and a.segment_of not in commands:
                raise r.fail(f"commands.{name}.args[{i}].segment_of", f"{a.segment_of!r} is not a command")
    conventions = {
        str(k): r.fact(v, f"conventions.{k}") for k, v in r.mapping(m.get("conventions") or {}, "conventions").items()
    }
    modes = []
    for i, mo in enumerate(r.seq(m.get("modes") or [], "modes")):
        mm = r.mapping(mo, f"modes[{i}]")
        modes.append(Fact(r.string(r.req(mm, "name", f"modes[{i}]"), f"modes[{i}].name"), r.conf(mm, f"modes[{i}]")))
    codes: dict[int, ErrorCode] = {}
    for i, ec in enumerate(r.seq(m.get("error_codes") or [], "error_codes")):
        p = f"error_codes[{i}]"
        em = r.mapping(ec, p)
        code = r.req(em, "code", p)
        if not isinstance(code, int):
            raise r.fail(f"{p}.code", "expected an integer")
        if code in codes:
            continue  # the 1.x tables list a few codes twice (PATH_PLANNING_TIMEOUT); the first wins
        codes[code] = ErrorCode(code, r.string(em.get("name") or f"CODE_{code}", f"{p}.name"), r.conf(em, p),
                                _opt_str(em.get("meaning")))
    policy = {}
    for k, v in r.mapping(m.get("error_policy") or {}, "error_policy").items():
        f = r.fact(v, f"error_policy.{k}")
        if not isinstance(f.value, int):
            raise r.fail(f"error_policy.{k}.value", "expected an integer error code")
        policy[str(k)] = f
    fb = conventions.get("csv_feedback_suffix")
    dl = conventions.get("csv_delayed_suffix")
    csv_topics: dict[str, tuple[CommandSpec, ReplyKind]] = {}
    for suffix, kind in ((str(fb.value) if fb else "Feedback", ReplyKind.FEEDBACK),
                         (str(dl.value) if dl else "Result", ReplyKind.DELAYED)):
        for name, c in commands.items():
            csv_topics[(name + suffix).lower()] = (c, kind)
    for name, c in commands.items():  # a topic's own name wins over a suffixed one
        csv_topics[name.lower()] = (c, ReplyKind.RESPONSE)
    return ApiSpec(
        version=str(meta.get("api_version", "2.4")),
        commands=commands,
        formation=_formation(r, r.req(m, "formation", "")),
        conventions=conventions,
        modes=tuple(modes),
        error_codes=codes,
        error_policy=policy,
        catalog=_catalog(catalog_raw, catalog_name),
        source_dir=source_dir,
        _by_lower={name.lower(): c for name, c in commands.items()},
        _csv_topics=csv_topics,
    )


@functools.lru_cache(maxsize=8)
def load_spec(rules_dir: Path | None = None, overlay: Path | None = None) -> ApiSpec:
    """The spec and rule catalog of `rules_dir` (default: the checkout's rules/, else the wheel's copy), with a
    site's rules overlay applied when given; loaded once per directory and overlay. Raises SpecError with a
    one-line message naming the file and the key."""
    d = rules_dir or default_rules_dir()
    api_path = d / API_FILE
    cat_path = d / CATALOG_FILE
    api_raw = _read_yaml(api_path)
    if overlay is not None:
        from analyzer.protocol.overlay import OverlayError, apply_overlay

        try:
            api_raw = apply_overlay(api_raw, _read_yaml(overlay), _display(overlay))
        except OverlayError as exc:
            raise SpecError(str(exc)) from None
    spec = build_spec(api_raw, _read_yaml(cat_path), d, _display(api_path), _display(cat_path))
    if overlay is not None:
        spec = dataclasses.replace(spec, overlay=_display(overlay))
    return spec


def _display(p: Path) -> str:
    try:
        return str(p.relative_to(Path.cwd()))
    except ValueError:
        return str(p)
