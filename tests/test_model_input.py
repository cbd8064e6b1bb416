"""Model files in: ``ldgba-rl check`` on PRISM, DRN and explicit (.tra/.lab/.sta) files of a
few hand-written models equals Storm's ``Pmax=? [φ]`` (sound mode) within 1e-6; errors name
the file, line and column; our own PRISM export reads back through Storm to the same max Pr.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import pytest

import ldgba_rl as L
from ldgba_rl import models

TOLERANCE = 1e-6

# A walk on 0..N with a slip, a detour through 'key', and a trap; constants N and p.
WALK = """mdp
const int N;
const double p = 0.8;
module walk
  s : [0..N] init 0;
  k : bool init false;
  [fwd]  s<N & s>=0 -> p:(s'=s+1) + (1-p):(s'=max(0,s-1));
  [key]  s=1 & !k -> 0.5:(k'=true) + 0.5:(s'=0);
  [stay] true -> true;
  [trap] s=2 -> 0.3:(s'=N) + 0.7:(s'=0);
endmodule
label "goal" = s=N & k;
label "bad" = s=0 & k;
label "mid" = s=2;
"""

# A DTMC with a probabilistic branch and a loop.
COIN = """dtmc
module coin
  c : [0..3] init 0;
  [] c=0 -> 0.25:(c'=1) + 0.75:(c'=2);
  [] c=1 -> 0.5:(c'=0) + 0.5:(c'=3);
  [] c>=2 -> true;
endmodule
label "heads" = c=3;
label "tails" = c=2;
"""

# (model text, constants, [(our formula, Storm's formula)])
CASES: list[tuple[str, str, dict[str, Any], list[tuple[str, str]]]] = [
    ("walk", WALK, {"N": 3}, [
        ("F goal", 'F "goal"'),
        ("G !bad", 'G !"bad"'),
        ("GF mid & F goal", '(G (F "mid")) & (F "goal")'),
        ("F goal & G !bad", '(F "goal") & (G !"bad")'),
        ("FG !mid", 'F (G !"mid")'),
    ]),
    ("walk5", WALK, {"N": 5}, [("F goal", 'F "goal"'), ("GF goal", 'G (F "goal")')]),
    ("coin", COIN, {}, [("F heads", 'F "heads"'), ("F tails", 'F "tails"'),
                        ("G !heads U tails", '(G !"heads") U "tails"')]),
]


def _stormpy() -> Any:
    return pytest.importorskip("stormpy", reason="stormpy (extra 'prism') is not installed")


def storm_pmax(path: Path, constants: dict[str, Any], formula: str) -> float:
    """Storm's Pmax (Pmin = P for a DTMC) of ``formula`` on the PRISM file, sound mode."""
    stormpy = _stormpy()
    program = stormpy.parse_prism_program(str(path))
    if constants:
        program = stormpy.instantiate_constants(program, constants)[0]
    op = "Pmax" if "MDP" in str(program.model_type) else "P"
    props = stormpy.parse_properties(f"{op}=? [ {formula} ]", program)
    model = stormpy.build_model(program, props)
    env = stormpy.environments.sound()
    result = stormpy.model_checking(model, props[0], only_initial_states=True, environment=env)
    return float(result.get_value(model.initial_states[0]))


def write_explicit(path: Path, constants: dict[str, Any]) -> Path:
    """The PRISM model as .tra/.lab/.sta files, written from Storm's explicit model (PRISM
    itself is not installed here; the layout is the PRISM manual's)."""
    stormpy = _stormpy()
    mdp = models.from_prism(path, constants)
    stem = path.with_suffix("")
    choices = sum(len(mdp.actions(s)) for s in range(mdp.num_states))
    tra = [f"{mdp.num_states} {choices} {mdp.num_transitions}"]
    for s in range(mdp.num_states):
        for c, a in enumerate(mdp.actions(s)):
            tra += [f"{s} {c} {t} {p!r} {a}" for t, p in mdp.successors(s, a)]
    aps = mdp.aps
    lab = [" ".join(f'{i}="{a}"' for i, a in enumerate(aps))]
    for s in range(mdp.num_states):
        (names, _), = mdp.labels(s)
        if names:
            lab.append(f"{s}: " + " ".join(str(aps.index(n)) for n in names))
    sta = ["(v)"] + [f"{s}:({s})" for s in range(mdp.num_states)]
    for ext, lines in ((".tra", tra), (".lab", lab), (".sta", sta)):
        stem.with_suffix(ext).write_text("\n".join(lines) + "\n", encoding="utf-8")
    assert stormpy is not None
    return stem.with_suffix(".tra")


def write_drn(path: Path, constants: dict[str, Any]) -> Path:
    """Storm's own DRN export of the PRISM model."""
    stormpy = _stormpy()
    program = stormpy.parse_prism_program(str(path))
    if constants:
        program = stormpy.instantiate_constants(program, constants)[0]
    model = stormpy.build_model(program, options=stormpy.BuilderOptions(build_full=True))
    out = path.with_suffix(".drn")
    stormpy.io.export_to_drn(model, str(out))
    return out


def const_args(constants: dict[str, Any]) -> list[str]:
    return [x for k, v in constants.items() for x in ("--const", f"{k}={v}")]


@pytest.mark.parametrize("name,text,constants,formulas", CASES, ids=[c[0] for c in CASES])
def test_check_equals_storm_through_every_format(name: str, text: str, constants: dict[str, Any],
                                                 formulas: list[tuple[str, str]], cli: Any,
                                                 tmp_path: Path) -> None:
    _stormpy()
    prism = tmp_path / f"{name}.nm"
    prism.write_text(text, encoding="utf-8")
    files = [(prism, const_args(constants)), (write_drn(prism, constants), []),
             (write_explicit(prism, constants), [])]
    for ours, theirs in formulas:
        expected = storm_pmax(prism, constants, theirs)
        for path, extra in files:
            proc = cli("check", str(path), ours, *extra)
            assert proc.returncode == 0, proc.stderr
            got = json.loads(proc.stdout)["max_p_phi"]
            assert abs(got - expected) < TOLERANCE, (path.name, ours, got, expected)


def test_our_prism_export_reads_back_through_storm(tmp_path: Path) -> None:
    _stormpy()
    mdp = L.MDP.office()
    ap = mdp.aps[0]
    ex = L.export_mdp(mdp, "prism")
    path = tmp_path / "office.prism"
    path.write_text(ex["text"], encoding="utf-8")
    back = L.MDP.from_prism(path)
    name = dict(ex["labels"])[ap]
    for f in (f"F {ap}", f"GF {ap}"):
        g = f.replace(ap, name)
        g = f"X ({g})" if ex["pseudo_start"] else g
        p = L.feasibility(mdp, L.Automaton.from_ltl(f)).max_p_phi
        q = L.feasibility(back, L.Automaton.from_ltl(g)).max_p_phi
        assert abs(p - q) < TOLERANCE, (f, p, q)


def test_every_label_is_an_ap(tmp_path: Path) -> None:
    _stormpy()
    path = tmp_path / "coin.pm"
    path.write_text(COIN, encoding="utf-8")
    mdp = models.load_model(path)
    assert {"init", "deadlock", "heads", "tails"} <= set(mdp.aps)
    with pytest.raises(L.LdgbaError, match="nosuch.*heads"):
        L.feasibility(mdp, L.Automaton.from_ltl("F nosuch"))


def test_drn_errors_name_file_line_and_column(cli: Any, tmp_path: Path) -> None:
    bad = tmp_path / "bad.drn"
    bad.write_text("@type: MDP\n@parameters\n\n@nr_states\n1\n@model\nstate 0 init\n"
                   "\taction a\n\t\t0 : zero\n", encoding="utf-8")
    with pytest.raises(L.MdpError) as info:
        L.MDP.from_drn(bad)
    assert (info.value.path, info.value.line, info.value.column) == (str(bad), 9, 7)
    proc = cli("check", str(bad), "F a")
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines() == [
        f"ldgba-rl: error: {bad}:9:7: expected a probability, found 'zero'"]
    sums = tmp_path / "sum.drn"
    sums.write_text("@type: MDP\n@parameters\n\n@nr_states\n1\n@model\nstate 0 init\n"
                    "\taction a\n\t\t0 : 0.5\n", encoding="utf-8")
    with pytest.raises(L.MdpError, match="state 's0', action 'a'"):
        L.MDP.from_drn(sums)


def test_explicit_error_names_the_lab_file(tmp_path: Path) -> None:
    (tmp_path / "m.tra").write_text("1 1 1\n0 0 0 1 a\n", encoding="utf-8")
    (tmp_path / "m.lab").write_text('0="init"\n0: 0 3\n', encoding="utf-8")
    with pytest.raises(L.MdpError) as info:
        models.load_model(tmp_path / "m.tra")
    assert str(info.value).startswith(f"{tmp_path / 'm.lab'}:2:6: ")
    (tmp_path / "n.tra").write_text("1 1 1\n0 0 0 1 a\n", encoding="utf-8")
    with pytest.raises(L.MdpError, match="labels file"):
        models.load_model(tmp_path / "n.tra")


def test_storm_errors_say_what_to_do(cli: Any, tmp_path: Path) -> None:
    _stormpy()
    walk = tmp_path / "walk.prism"
    walk.write_text(WALK, encoding="utf-8")
    proc = cli("check", str(walk), "F goal")
    assert proc.returncode == 2 and "undefined constant N" in proc.stderr
    assert "--const" in proc.stderr and "Traceback" not in proc.stderr
    with pytest.raises(L.MdpError, match="unknown constant M"):
        models.load_model(walk, constants="N=3,M=2")
    ctmc = tmp_path / "c.sm"
    ctmc.write_text("ctmc\nmodule m\n x : [0..1] init 0;\n [] x=0 -> 2:(x'=1);\nendmodule\n",
                    encoding="utf-8")
    with pytest.raises(L.MdpError, match="CTMC model; ldgba-rl needs an MDP or DTMC"):
        models.load_model(ctmc, format="prism")
    bad = tmp_path / "bad.nm"
    bad.write_text("mdp\nmodule m\n x : [0..1] init 0;\n [] x=0 -> 0.5:(x=1);\nendmodule\n",
                   encoding="utf-8")
    proc = cli("check", str(bad), "F a")
    assert proc.returncode == 2
    assert proc.stderr.splitlines() == [
        f"ldgba-rl: error: {bad}:4:16: expecting <assignment list>"], proc.stderr
    assert proc.stdout == ""
    multi = tmp_path / "multi.prism"
    multi.write_text("mdp\nmodule m\n x : [0..1];\n [] true -> true;\nendmodule\n"
                     "init true endinit\n", encoding="utf-8")
    with pytest.raises(L.MdpError, match="2 initial states"):
        L.MDP.from_prism(multi)


def test_without_stormpy_the_error_names_the_extra(monkeypatch: pytest.MonkeyPatch,
                                                   tmp_path: Path) -> None:
    monkeypatch.setitem(sys.modules, "stormpy", None)
    path = tmp_path / "coin.pm"
    path.write_text(COIN, encoding="utf-8")
    with pytest.raises(L.MdpError, match=r"pip install 'ldgba-rl\[prism\]'"):
        models.load_model(path)


def test_constants_as_dict_or_string() -> None:
    assert models.parse_constants({"N": 4, "p": 0.5, "b": True}) == {
        "N": "4", "p": "0.5", "b": "true"}
    assert models.parse_constants("N=4, K=2") == {"N": "4", "K": "2"}
    with pytest.raises(L.MdpError, match="NAME=VALUE"):
        models.parse_constants("N")


def test_convert_round_trips(cli: Any, tmp_path: Path) -> None:
    src = tmp_path / "office.json"
    src.write_text(L.MDP.office().to_json(), encoding="utf-8")
    proc = cli("convert", str(src), "--to", "drn", "-o", str(tmp_path / "office.drn"))
    assert proc.returncode == 0, proc.stderr
    proc = cli("convert", str(tmp_path / "office.drn"), "--to", "json")
    assert proc.returncode == 0, proc.stderr
    back = L.MDP.from_json(proc.stdout)
    assert back.num_states == L.MDP.from_drn(tmp_path / "office.drn").num_states
    proc = cli("convert", str(src), "--to", "prism")
    assert proc.returncode == 0 and proc.stdout.startswith("// ldgba-rl export")


def test_scenario_with_a_drn_file(tmp_path: Path) -> None:
    drn = tmp_path / "m.drn"
    drn.write_text("@type: DTMC\n@parameters\n\n@nr_states\n2\n@model\nstate 0 init\n"
                   "\t\t1 : 1\nstate 1 goal\n\t\t1 : 1\n", encoding="utf-8")
    toml = tmp_path / "s.toml"
    toml.write_text('formula = "F goal"\n[mdp]\nkind = "drn"\nfile = "m.drn"\n'
                    "[train]\nepisodes = 10\nhorizon = 5\n", encoding="utf-8")
    sc = L.Scenario.from_toml(toml)
    assert sc.mdp().aps == ["init", "goal"]


def test_jani_equals_storm(cli: Any, tmp_path: Path) -> None:
    stormpy = _stormpy()
    prism = tmp_path / "walk.nm"
    prism.write_text(WALK, encoding="utf-8")
    jani = tmp_path / "walk.jani"
    stormpy.io.export_jani_to_file(jani, stormpy.parse_prism_program(str(prism)).to_jani())
    expected = storm_pmax(prism, {"N": 4}, 'F "goal"')
    proc = cli("check", str(jani), "F goal", "--const", "N=4")
    assert proc.returncode == 0, proc.stderr
    assert abs(json.loads(proc.stdout)["max_p_phi"] - expected) < TOLERANCE
    assert L.MDP.from_jani(jani, {"N": 4}).num_states == models.from_prism(prism, "N=4").num_states


def _jani_with_a_real(path: Path) -> None:
    """A JANI MDP with a transient real variable (a reward, as in Storm's
    `tiny_rewards.jani`; it has no fixed-width field in Storm's UMB export of the
    valuations): from s = 0, `go` reaches s = 1 (goal) with probability 0.3 and stays
    otherwise, `stop` moves to the trap s = 2."""
    def edge(action: str, s: int, dests: list[tuple[float, int]]) -> dict[str, Any]:
        # Silent edges: a named action not in a sync vector of `system` never fires.
        return {"location": "l", "comment": action,
                "guard": {"exp": {"op": "=", "left": "s", "right": s}},
                "destinations": [{"location": "l", "probability": {"exp": p},
                                  "assignments": [{"ref": "s", "value": t},
                                                  {"ref": "x", "value": 0.5}]}
                                 for p, t in dests]}
    model = {
        "jani-version": 1, "name": "real", "type": "mdp", "features": [],
        "variables": [
            {"name": "s", "type": {"kind": "bounded", "base": "int", "lower-bound": 0,
                                   "upper-bound": 2}, "initial-value": 0},
            {"name": "x", "type": "real", "transient": True, "initial-value": 0.0}],
        "properties": [],
        "automata": [{"name": "a", "locations": [{"name": "l"}], "initial-locations": ["l"],
                      "edges": [edge("go", 0, [(0.3, 1), (0.7, 0)]), edge("stop", 0, [(1, 2)]),
                                edge("go", 1, [(1, 1)]), edge("go", 2, [(1, 2)])]}],
        "system": {"elements": [{"automaton": "a"}], "syncs": []},
        "constants": [],
    }
    # Labels come from the JANI model's transient boolean variables; add `goal` as one.
    model["variables"].append({"name": "goal", "type": "bool", "transient": True,
                               "initial-value": False})
    model["automata"][0]["locations"] = [{"name": "l", "transient-values": [
        {"ref": "goal", "value": {"op": "=", "left": "s", "right": 1}}]}]
    path.write_text(json.dumps(model), encoding="utf-8")


def test_jani_with_a_real_variable_goes_through_drn(cli: Any, tmp_path: Path) -> None:
    _stormpy()
    jani = tmp_path / "real.jani"
    _jani_with_a_real(jani)
    proc = cli("check", str(jani), "F goal")
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["max_p_phi"] == pytest.approx(1.0, abs=1e-6)
    mdp = models.load_model(jani)
    assert mdp.num_states == 3


def test_storm_explicit_files_are_read_through_storm(cli: Any, tmp_path: Path) -> None:
    # Storm's explicit dialect: a type line, then `state choice target probability`; labels
    # declared in the .lab file. From 0, choice 0 reaches goal (2) with 1/4 and the trap (3)
    # otherwise; choice 1 goes to state 1, which reaches goal with 1/2: max Pr(F goal) = 1/2.
    _stormpy()
    (tmp_path / "m.tra").write_text(
        "mdp\n0 0 2 0.25\n0 0 3 0.75\n0 1 1 1\n1 0 2 0.5\n1 0 3 0.5\n2 0 2 1\n3 0 3 1\n",
        encoding="utf-8")
    (tmp_path / "m.lab").write_text("#DECLARATION\ninit deadlock goal\n#END\n0 init\n2 goal\n",
                                    encoding="utf-8")
    mdp = models.load_model(tmp_path / "m.tra")
    assert mdp.num_states == 4 and "goal" in mdp.aps
    proc = cli("check", str(tmp_path / "m.tra"), "F goal")
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["max_p_phi"] == pytest.approx(0.5, abs=1e-6)


def test_a_constant_given_twice_and_a_directory_are_refused(tmp_path: Path) -> None:
    with pytest.raises(L.MdpError, match="constant N given twice \\(3 and 4000\\)"):
        models.parse_constants("N=3,N=4000")
    (tmp_path / "m.prism").mkdir()
    with pytest.raises(L.MdpError, match="a directory, not a file"):
        models.load_model(tmp_path / "m.prism")
