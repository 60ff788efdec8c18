"""The layer contract, read from the source: who may import whom.

Static (ast) rather than run-time, so an import tucked inside a function counts too:
a lazy import is still a dependency. The rules:

- the Slocum formats (`engine.slocum`) import nothing above them: the standard library,
  each other, `engine.utc`, `engine.errors` and `engine.files` (the one atomic write);
- `engine.checks.gate` is a pure decision and imports nothing of the engine but the modes' words; `engine.checks.plausibility`, beside
  it, only the gate, geometry and the safety rules' polygons;
- the planner (`engine.gplan`) never reaches for the simulator, the dockserver, the journal
  or the cycle; the simulator (`engine.gsim`) never for the planner, the journal or the cycle;
- nothing under `engine/` imports the TUI (`genios_tui`), Textual or Rich;
- the netCDF stack (xarray, netCDF4, h5netcdf, dask, cftime) only from the forecast readers;
- a package's `__init__.py` imports nothing, so asking for `engine.flow.base` never
  drags in every flow field (or numpy-heavy planning) as a side effect;
- only the command layer imports `engine.commands` and `engine.cli`;
- the core (the formats, the forecasts, the glider model, the planner, the dockserver, the journal
  and the checks) never imports the alerts or the report, which read the core's results;
- the control socket's clients (`engine.control.client`, the TUI) never import the running engine
  (`engine.run`): attaching to a socket must not load the cycle, the planner and numpy;
- the configuration is the ground: `engine.config`, its sections (`engine.settings`) and `engine.schema`
  import no feature package; only a section's `build()` asks its feature for the runtime object it makes.
"""
from __future__ import annotations

import ast
import functools
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
ENGINE = ROOT / "engine"
STDLIB = set(sys.stdlib_module_names) | {"__future__"}
NETCDF_STACK = {"xarray", "netCDF4", "h5netcdf", "dask", "cftime"}
# Modules that read (or write) forecast files; the only ones allowed the netCDF stack.
FORECAST_READERS = ("engine.flow.adcirc", "engine.flow.grid", "engine.flow.ncfile", "engine.flow.demo_ocean")


def module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


@functools.lru_cache(maxsize=None)
def syntax_tree(path: Path) -> ast.Module:
    """Each module parsed once for all the rules (a rule walks every module of the engine)."""
    return ast.parse(path.read_text(encoding="utf-8"), filename=str(path))


@functools.lru_cache(maxsize=None)
def imports(path: Path, *, top_level_only: bool = False) -> frozenset[str]:
    tree = syntax_tree(path)
    nodes = tree.body if top_level_only else ast.walk(tree)
    found: set[str] = set()
    package = module_name(path) if path.name == "__init__.py" else module_name(path).rpartition(".")[0]
    for node in nodes:
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")
                anchor = anchor[:len(anchor) - node.level + 1]
                base = ".".join(anchor + ([base] if base else []))
            found.add(base)
            # `from engine import gate` imports the module engine.checks.gate
            found |= {f"{base}.{alias.name}" for alias in node.names
                      if (ENGINE.parent / (base + "." + alias.name).replace(".", "/")).with_suffix(".py").exists()}
    return frozenset(found)


def engine_modules() -> dict[str, Path]:
    return {module_name(p): p for p in sorted(ENGINE.rglob("*.py"))}


def within(name: str, *packages: str) -> bool:
    return any(name == p or name.startswith(p + ".") for p in packages)


def violations(rule) -> list[str]:
    out = []
    for name, path in engine_modules().items():
        for imported in sorted(imports(path)):
            why = rule(name, imported)
            if why:
                out.append(f"{name} imports {imported}: {why}")
    return out


def test_the_walk_sees_the_engine():
    names = engine_modules()
    assert {"engine.slocum.dialog", "engine.checks.gate", "engine.gplan.tracking", "engine.gsim.glider"} <= set(names)
    assert "engine.slocum.surfacing" in imports(names["engine.slocum.dialog"])


def test_formats_import_nothing_above_them():
    def rule(name, imported):
        if not within(name, "engine.slocum"):
            return None
        top = imported.partition(".")[0]
        if top in STDLIB or within(imported, "engine.slocum", "engine.utc", "engine.errors", "engine.files"):
            return None
        return ("the Slocum formats may use only the standard library, each other, engine.utc, engine.errors "
                "and engine.files")
    assert violations(rule) == []


def test_the_gate_is_pure():
    def rule(name, imported):
        if imported == "engine.settings.modes":
            return None   # the modes' words, nothing more
        if name == "engine.checks.gate" and (within(imported, "engine") or imported.partition(".")[0] not in STDLIB):
            return "the gate decides from its arguments alone"
        return None
    assert violations(rule) == []


def test_plausibility_is_pure():
    def rule(name, imported):
        if name != "engine.checks.plausibility":
            return None
        allowed = ("engine.checks.gate", "engine.geo", "engine.checks.safety")
        if imported.partition(".")[0] in STDLIB | {"numpy"} or imported in allowed:
            return None
        return "plausibility judges from its arguments alone (the gate's clock rule, geometry, polygons)"
    assert violations(rule) == []


def test_planner_and_simulator_keep_to_their_side():
    engine_side = ("engine.dockserver", "engine.journal", "engine.run", "engine.simulate")

    def rule(name, imported):
        if within(name, "engine.gplan") and within(imported, "engine.gsim", *engine_side):
            return "the planner predicts; it never reaches the simulator, the dockserver or the journal"
        if within(name, "engine.gsim") and within(imported, "engine.gplan", *engine_side[1:]):
            return "the simulator plays the glider; it never reaches the planner or the engine's state"
        return None
    assert violations(rule) == []


def test_the_engine_never_imports_the_tui_stack():
    def rule(name, imported):
        if imported.partition(".")[0] in ("genios_tui", "textual", "rich"):
            return "engine/ runs headless; the TUI is a client of it"
        return None
    assert violations(rule) == []


def test_only_forecast_readers_touch_the_netcdf_stack():
    def rule(name, imported):
        if imported.partition(".")[0] in NETCDF_STACK and not within(name, *FORECAST_READERS):
            return f"only {', '.join(FORECAST_READERS)} may read netCDF"
        return None
    assert violations(rule) == []


def test_package_inits_import_nothing():
    eager = []
    for init in sorted(ENGINE.rglob("__init__.py")):
        found = imports(init, top_level_only=True) - {"__future__"}
        if found:
            eager.append(f"{module_name(init)} imports {', '.join(sorted(found))}")
    assert eager == [], "package __init__ files must not import (callers ask for the module they need)"


def test_the_glider_model_stands_alone():
    def rule(name, imported):
        if within(name, "engine.glider") and within(imported, "engine") and not within(
                imported, "engine.glider", "engine.geo", "engine.flow.base"):
            return "the one glider model knows geometry and the flow interface, nothing of planner or simulator"
        return None
    assert violations(rule) == []


def test_only_commands_import_commands():
    def rule(name, imported):
        if within(imported, "engine.commands", "engine.cli") and not within(name, "engine.commands", "engine.cli"):
            return "commands are the top layer"
        return None
    assert violations(rule) == []


CORE = ("engine.slocum", "engine.flow", "engine.glider", "engine.gplan", "engine.dockserver", "engine.journal",
        "engine.checks", "engine.geo", "engine.utc", "engine.errors", "engine.files")


def test_the_core_never_imports_alerts_or_report():
    def rule(name, imported):
        if within(name, *CORE) and within(imported, "engine.alerts", "engine.report"):
            return "alerts and the report read the core's results; the core never calls up to them"
        return None
    assert violations(rule) == []


def test_control_clients_never_import_the_running_engine():
    clients = [p for p in sorted((ROOT / "genios_tui").rglob("*.py"))] + [ENGINE / "control" / "client.py",
                                                                          ENGINE / "control" / "protocol.py"]
    found = [f"{module_name(p)} imports {i}" for p in clients for i in sorted(imports(p))
             if within(i, "engine.run", "engine.simulate", "engine.gplan", "engine.config")]
    assert found == [], "a client attaches to a socket; the engine's cycle, planner and config stay in the engine"


def test_a_fresh_tui_link_loads_neither_the_loop_nor_the_cycle():
    import subprocess
    probe = ("import sys, genios_tui.link; "
             "print(sorted(m for m in sys.modules if m.startswith(('engine.run', 'engine.gplan', 'numpy'))))")
    out = subprocess.run([sys.executable, "-c", probe], cwd=ROOT, capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]", out


# What the configuration describes and never imports, but for a section's build(): the features.
FEATURES = ("engine.alerts", "engine.report", "engine.dockserver", "engine.gplan", "engine.gsim", "engine.glider",
            "engine.checks", "engine.journal", "engine.run", "engine.simulate", "engine.control", "engine.commands",
            "engine.replay", "engine.cli")


def imports_outside_build(path: Path) -> set[str]:
    """The imports of a module but for those inside a function named `build`."""
    tree = syntax_tree(path)
    builds = [n for n in ast.walk(tree) if isinstance(n, ast.FunctionDef) and n.name == "build"]
    inside = {id(m) for b in builds for m in ast.walk(b)}
    found: set[str] = set()
    for node in ast.walk(tree):
        if id(node) in inside:
            continue
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and not node.level:
            found.add(node.module or "")
    return found


def test_the_configuration_is_the_ground():
    ground = {n: p for n, p in engine_modules().items() if within(n, "engine.config", "engine.settings", "engine.schema")}
    assert {"engine.config", "engine.schema", "engine.settings.alerts", "engine.settings.simulation"} <= set(ground)
    found = [f"{name} imports {i}" for name, path in ground.items() for i in sorted(imports_outside_build(path))
             if within(i, *FEATURES)]
    assert found == [], "every feature reads the configuration; the configuration reads none of them"


def test_the_features_read_the_configuration_not_the_other_way():
    # alerts.facts reads GliderConfig: downward now, since engine.config imports nothing of the alerts
    names = engine_modules()
    assert "engine.config" in imports(names["engine.alerts.facts"])
    assert not any(within(i, "engine.alerts") for i in imports_outside_build(names["engine.config"]))
