"""The tolerances and caps each technique declares (app/techniques/tolerances.py): every rule
names only the technique's own options and values (a renamed option or value cannot silently
drop a rule), every rule decides some state (none is shadowed by the rules above it), the
lookup gives the known bounds, and a rule taken away makes the cases it covers fail."""

from __future__ import annotations

import copy

import pytest

from app.compare import bound_for, cap_for, compare_case, tolerance_for
from app.cpu.sampling import MODELS as ARITHMETIC
from app.techniques import TECHNIQUES, Technique, get
from app.techniques.base import Range
from app.techniques.tolerances import TEXEL_EDGES, Cap, Numbers, Rule, Rules, Tolerance

SIZE = (128, 128)  # the size the bounds were measured at, as the grid draws


def problems(technique) -> list[str]:
    """What is wrong with a technique's declared rules, one line each."""
    found = [f"{technique.name}: option {o.name!r} hides the reference's model"
             for o in technique.options if o.name == "model"]
    for kind, rules, bound, model in (("tolerances", technique.tolerances, Tolerance, True),
                                      ("caps", technique.caps, Cap, False)):
        if not isinstance(rules.default, bound):
            found.append(f"{technique.name} {kind}: the default is not a {bound.__name__}")
        for rule in rules.rules:
            where = f"{technique.name} {kind} {dict(rule.when)}"
            if not isinstance(rule.bound, bound):
                found.append(f"{where}: not a {bound.__name__}")
            if not rule.when:
                found.append(f"{where}: no condition, which is the default's place")
            found += [f"{where}: {problem}" for name, condition in rule.when.items()
                      if (problem := condition_problem(technique, name, condition, model))]
    return found


def condition_problem(technique, name: str, condition, model: bool) -> str | None:
    if model and name == "model":
        values = condition if isinstance(condition, tuple) else (condition,)
        unknown = [v for v in values if v not in ARITHMETIC]
        return f"model {unknown} is not one of {sorted(ARITHMETIC)}" if unknown else None
    options = {option.name: option for option in technique.options}
    if name not in options:
        return f"{name!r} is not an option of {technique.name}"
    option = options[name]
    if isinstance(condition, Numbers):
        if not isinstance(option.domain, Range):
            return f"Numbers on {name}, which is not a range"
        holds = [value in condition for value in option.values]
        return None if any(holds) and not all(holds) else \
            f"{condition} holds for {'every' if all(holds) else 'none'} of {name}'s values"
    values = condition if isinstance(condition, tuple) else (condition,)
    unknown = [v for v in values if not option.accepts(v)]
    return f"{name} has no value {unknown}" if unknown else None


def candidate_states(technique) -> list[dict]:
    """The grid's states and, for each range a rule tests by Numbers, each of its samples set
    in every combination (the window and --set reach them; the grid draws each in one)."""
    tested = {name for kind in (technique.tolerances, technique.caps) for rule in kind.rules
              for name, condition in rule.when.items() if isinstance(condition, Numbers)}
    combinations = technique.combinations() if tested else []
    return list(technique.states()) + [
        technique.canonical({**state, name: value}) for name in tested
        for state in combinations for value in technique.option(name).values]


@pytest.mark.parametrize("technique", TECHNIQUES, ids=lambda t: t.name)
def test_every_rule_names_only_the_techniques_options_and_values(technique):
    assert problems(technique) == []


def test_a_technique_without_tolerances_is_refused():
    class Undeclared(Technique):
        name, title, summary, options = "undeclared", "Undeclared", "no bounds", ()

    with pytest.raises(ValueError, match="undeclared: no tolerances declared"):
        Undeclared()


def test_a_renamed_option_or_value_is_reported():
    renamed = copy.copy(get("minification"))
    bound = Tolerance(0, 0.0, "any")
    renamed.tolerances = Rules(
        Rule({"filtre": "NEAREST"}, bound), Rule({"filter": "NEAREST_ISH"}, bound),
        Rule({"model": "llvmpip"}, bound), Rule({"texture": "image", "bias": Numbers(above=9)},
                                                bound),
        Rule({"scene": Numbers(below=1)}, bound), Rule({}, bound),
        Rule({"filter": "LINEAR"}, Cap(0.1, "a cap among tolerances")), default=bound)
    renamed.caps = Rules(Rule({"model": "llvmpipe"}, Cap(0.1, "caps know no model")),
                         default=bound)
    found = problems(renamed)
    assert len(found) == 9, found
    for fragment in ("'filtre' is not an option", "filter has no value ['NEAREST_ISH']",
                     "model ['llvmpip'] is not one of", "holds for none of bias's values",
                     "Numbers on scene, which is not a range", "no condition",
                     "not a Tolerance", "caps {'model': 'llvmpipe'}: 'model' is not an option",
                     "caps: the default is not a Cap"):
        assert any(fragment in line for line in found), (fragment, found)


@pytest.mark.parametrize("technique", TECHNIQUES, ids=lambda t: t.name)
def test_every_rule_decides_some_state(technique):
    """A rule no state reaches is dead: shadowed by a broader rule above it, or matching a
    combination the technique cannot draw."""
    decided = set()
    for state in candidate_states(technique):
        decided |= {id(tolerance_for(technique, state, model)) for model in ARITHMETIC}
        decided.add(id(cap_for(technique, state)))
    for kind in (technique.tolerances, technique.caps):
        dead = [dict(rule.when) for rule in kind.rules if id(rule.bound) not in decided]
        assert dead == [], f"{technique.name}: rules no state reaches: {dead}"


@pytest.mark.parametrize("name, settings, model, max_lsb, max_tie_share", [
    ("texture-mapping", {"filter": "NEAREST"}, "spec", 0, 0.02),
    ("texture-mapping", {"wrap": "REPEAT"}, "llvmpipe", 0, 0.15),  # 8-bit weights, modelled
    ("texture-mapping", {"wrap": "MIRRORED_REPEAT"}, "llvmpipe", 1, 0.02),  # float path
    ("texture-mapping", {"wrap": "REPEAT"}, "spec", 1, 0.02),
    ("blend-modes", {"rgb": "DOT3_RGB"}, "spec", 2, 0.08),
    ("magnification", {"filter": "NEAREST", "zoom": 2.5}, "spec", 0, 0.06),
    ("magnification", {"filter": "NEAREST", "zoom": 2.0}, "spec", 0, 0.02),
    ("minification", {"filter": "LINEAR_MIPMAP_LINEAR", "bias": -2.0}, "spec", 8, 0.25),
    ("minification", {"filter": "LINEAR_MIPMAP_LINEAR", "bias": -1.75}, "spec", 8, 0.10),
    ("mipmap-levels", {"filter": "LINEAR_MIPMAP_NEAREST", "max_lod": 2.9}, "spec", 1, 0.2),
    ("mipmap-levels", {"filter": "LINEAR_MIPMAP_NEAREST", "max_lod": 3.0}, "spec", 1, 0.08),
])
def test_the_known_cases_get_their_bounds(name, settings, model, max_lsb, max_tie_share):
    technique = get(name)
    tolerance = tolerance_for(name, technique.state(settings), model)
    assert (tolerance.max_lsb, tolerance.max_tie_share) == (max_lsb, max_tie_share)


def test_anisotropy_is_bounded_statistically_and_caps_fall_back_to_texel_edges():
    minification = get("minification")
    anisotropic = minification.state({"filter": "LINEAR_MIPMAP_LINEAR", "anisotropy": 2.0})
    assert tolerance_for(minification, anisotropic).statistical
    assert not tolerance_for(minification, minification.state()).statistical
    levels = get("mipmap-levels")
    assert cap_for(levels, levels.state({"view": "colours"})).max_unconstrained == 0.60
    assert cap_for(levels, levels.state({"view": "chain"})) is TEXEL_EDGES
    assert bound_for(Rules(default=TEXEL_EDGES), {"view": "chain"}) is TEXEL_EDGES


def without(technique, kind: str, settings: dict):
    """A copy of `technique` whose `kind` (tolerances or caps) lacks the rule that decides
    the state `settings`: compare reads the technique it is given, so the copy is judged
    by what is left."""
    rules = getattr(technique, kind)
    state = technique.state(settings)
    decided = (tolerance_for(technique, state) if kind == "tolerances"
               else cap_for(technique, state))
    kept = [rule for rule in rules.rules if rule.bound is not decided]
    assert len(kept) == len(rules.rules) - 1
    stripped = copy.copy(technique)
    setattr(stripped, kind, Rules(*kept, default=rules.default))
    return stripped, state


@pytest.mark.parametrize("name, kind, settings, model", [
    # texel edges on pixel centres every few pixels at a fractional zoom: 3.5% ties, over
    # the 2% that NEAREST allows elsewhere
    ("magnification", "tolerances", {"filter": "NEAREST", "zoom": 2.5}, "spec"),
    # about half the pixels may show either of two level colours: over the default cap
    ("mipmap-levels", "caps", {"view": "colours"}, "conformance"),
])
def test_a_rule_taken_away_fails_the_cases_it_covers(renderer, name, kind, settings, model):
    if model != "conformance" and "llvmpipe" not in renderer.gl.renderer.lower():
        pytest.skip(f"the tolerances around one reference were measured on llvmpipe; the "
                    f"driver is {renderer.gl.renderer}")
    technique = get(name)
    stripped, state = without(technique, kind, settings)
    assert compare_case(renderer, technique, state, SIZE, model=model).metrics.passed
    case = compare_case(renderer, stripped, state, SIZE, model=model)
    assert not case.metrics.passed and max(case.metrics.max_lsb) == 0  # only the share fails
