import pytest

from expnet import Params, ParamsError


def test_defaults_are_table_4_and_our_speeds():
    p = Params()
    assert (p.position_variance, p.v_variance, p.w_variance) == (2000.0, 750.0, 1.5)
    assert (p.experience_prior, p.experience_threshold, p.link_threshold) == (0.9, 0.5, 0.5)
    assert p.timeout_frames == 50
    assert p.actions == ((100.0, 0.0), (-100.0, 0.0), (0.0, 5.0), (0.0, -5.0))
    assert p.failure_time == 600.0
    assert (p.motor_source, p.restart_links, p.separate_goal, p.explore_after_stall) == (
        "commanded",
        True,
        True,
        False,
    )
    # issue 12's remedies, on since 0.3: Table 4's transition prior, unseen and stalled outcomes
    assert (p.recognition_prior, p.unseen_outcomes, p.stall_outcomes) == ("transition", 1.0, True)


def test_params_are_frozen():
    with pytest.raises(AttributeError):
        Params().failure_time = 1.0  # type: ignore[misc]


def test_to_dict_round_trips():
    p = Params(forward_speed=80.0, failure_time=300)
    assert Params.from_dict(p.to_dict()) == p


def test_from_toml(tmp_path):
    f = tmp_path / "p.toml"
    f.write_text("forward_speed = 50\nturn_speed = 4.5\n")
    p = Params.from_toml(f)
    assert p.forward_speed == 50.0 and p.turn_speed == 4.5 and p.v_variance == 750.0
    g = tmp_path / "q.toml"
    g.write_text("[params]\nfailure_time = 100\n")
    assert Params.from_toml(g).failure_time == 100.0


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("bogus = 1\n", "unknown parameter 'bogus'"),
        ("forward_speed = 'fast'\n", "'forward_speed' must be a number"),
        ("forward_speed = -1\n", "'forward_speed' must be > 0"),
        ("experience_prior = 1.5\n", "'experience_prior' must lie in [0, 1]"),
        ("min_feature_size = 2.5\n", "'min_feature_size' must be an integer"),
        ("forward_speed = nan\n", "'forward_speed' must be finite"),
        ("forward_speed = \n", "not valid TOML"),
        ("failure_time = true\n", "'failure_time' must be a number"),
        ("restart_links = 1\n", "'restart_links' must be true or false"),
        ("motor_source = 'wheels'\n", "'motor_source' must be one of ('commanded', 'measured')"),
    ],
)
def test_bad_toml_gives_one_clear_error(tmp_path, text, fragment):
    f = tmp_path / "bad.toml"
    f.write_text(text)
    with pytest.raises(ParamsError) as err:
        Params.from_toml(f)
    assert fragment in str(err.value) and str(f) in str(err.value)


def test_missing_toml(tmp_path):
    with pytest.raises(ParamsError, match="no such parameter file"):
        Params.from_toml(tmp_path / "none.toml")


def test_the_shipped_literal_reading_loads():
    from pathlib import Path

    p = Params.from_toml(Path(__file__).parents[2] / "examples" / "literal.toml")
    literal = {
        "motor_source": "measured",
        "restart_links": False,
        "separate_goal": False,
        "explore_after_stall": False,
        "unseen_outcomes": 0.0,
        "stall_outcomes": False,
        "goal_centre": False,
    }
    assert {name: getattr(p, name) for name in literal} == literal
    changed = {k for k, v in p.to_dict().items() if v != Params().to_dict()[k]}
    assert changed == set(literal) - {"explore_after_stall"}  # everything else at its default


# --- fuzz: any TOML text or value is refused with a ParamsError or gives valid Params -----------

from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

NAMES = sorted(Params().to_dict())
values = st.one_of(
    st.none(), st.booleans(), st.integers(), st.floats(), st.text(max_size=6), st.just(10**400),
    st.lists(st.integers(), max_size=2),
)  # fmt: skip


@settings(max_examples=300, deadline=None, derandomize=True)
@given(st.dictionaries(st.sampled_from([*NAMES, "nonsense"]), values, max_size=3))
def test_any_parameter_values_are_refused_or_valid(changes):
    try:
        p = Params.from_dict(changes)
    except ParamsError as err:
        assert "\n" not in str(err)
        return
    default = Params().to_dict()
    for name, value in p.to_dict().items():
        assert type(value) is type(default[name]) or {type(value), type(default[name])} == {int, float}
        if isinstance(value, float):
            assert value == value and abs(value) != float("inf")


@settings(
    max_examples=200,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
)
@given(st.text(max_size=60))
def test_any_toml_text_is_refused_or_valid(tmp_path, text):
    path = tmp_path / "p.toml"
    path.write_text(text, encoding="utf-8")
    try:
        Params.from_toml(path)
    except ParamsError as err:
        assert "\n" not in str(err)
