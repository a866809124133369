"""Hostile input to the sweep, Sobol, map, clearance, optimize and vaulter entry points: a correct answer
or one clear error naming the argument, never a silent run of nonsense, a hang or a wrong number."""

from __future__ import annotations

import math
import sys
import warnings

import numpy as np
import pytest

import polevault as pv
from polevault import cli
from polevault.uncertainty import distributed

EPS2 = {"eps": [0.1, 0.11]}


# --- a sweep keyword that is wrong at every point is a usage error, not a table of failed rows ---------


@pytest.mark.parametrize(
    ("keywords", "named"),
    [
        ({"sigma": math.nan}, "`sigma`"),
        ({"sigma": math.inf}, "`sigma`"),
        ({"sigma": 1e308}, "`sigma`"),
        ({"sigma": -0.1}, "`sigma`"),
        ({"sigma": True}, "`sigma`"),
        ({"sigma": {"bogus": 0.1}}, "`sigma`"),
        ({"dt": 0.0}, "`dt`"),
        ({"dt": math.nan}, "`dt`"),
        ({"vartheta0": math.nan}, "`vartheta0`"),
        ({"vartheta0": -1.0}, "`vartheta0`"),
        ({"theta0": 2.0}, "`theta0`"),
        ({"random": ("bogus",)}, "`random`"),
        ({"random": ("eps", "eps")}, "`random`"),
        ({"uncertain": {"eps": "bogus:0.1"}}, "`uncertain"),
        ({"uncertain": {"eps": pv.Normal(0.05)}, "sigma": 0.05}, "`sigma`"),
        ({"t": ["a"]}, "`t`"),
        ({"correlation": [[1.0, 1.5], [1.5, 1.0]]}, "correlation"),
    ],
)
def test_sweep_refuses_a_fixed_keyword_wrong_at_every_point(keywords, named):
    with pytest.raises(ValueError, match=named):
        pv.sweep(EPS2, method="pm1", **keywords)


def test_sweep_refuses_a_collocation_q_every_point_would_refuse():
    with pytest.raises(ValueError, match="`q`"):
        pv.sweep(EPS2, method="collocation", q=1000)


def test_sweep_keeps_a_point_dependent_failure_in_its_row():
    # theta0 = 1.5 rad has no ideal takeoff: that point alone fails, the sweep itself runs
    res = pv.sweep({"theta0": [math.radians(30), 1.5]}, method="pm1")
    assert [row["status"] for row in res.rows] == ["ok", "failed"]


@pytest.mark.parametrize("sigma", ["nan", "inf", "1e308", "-1"])
def test_sweep_cli_wrong_sigma_is_a_usage_error_before_any_point(sigma, capsys, tmp_path):
    out = tmp_path / "o"
    assert cli.main(["sweep", "--grid", "eps=0.08:0.12:2", "--quiet", "--sigma", sigma, "--out", str(out)]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and "`sigma`" in captured.err and len(captured.err.strip().splitlines()) == 1
    assert not out.exists() or not any(out.iterdir())


# --- Monte Carlo Sobol: a huge n is not a list of every block range ------------------------------------


def test_block_ranges_are_lazy_for_a_huge_number_of_blocks():
    ranges = distributed.block_ranges(10**7, 3)
    assert sys.getsizeof(ranges) < 10_000  # not 3.3 million tuples held at once
    assert len(ranges) == -(-(10**7) // 3)
    assert ranges[0] == (0, 3) and ranges[-1] == (9_999_999, 10**7) and ranges[1] == (3, 6)
    assert list(distributed.block_ranges(7, 3)) == [(0, 3), (3, 6), (6, 7)]


# --- Monte Carlo Sobol: intervals from too few blocks or replicates say so ------------------------------


@pytest.mark.parametrize(("n", "n_boot", "named"), [(64, 200, "`n`"), (256, 200, "`n`"), (2048, 1, "`n_boot`")])
def test_sobol_mc_warns_when_its_intervals_cannot_mean_anything(n, n_boot, named):
    with pytest.warns(RuntimeWarning, match=named):
        pv.sobol(method="mc", n=n, n_boot=n_boot, outputs=["apex"], dt=1e-2)


def test_sobol_mc_does_not_warn_with_enough_blocks_and_replicates():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        pv.sobol(method="mc", n=2048, n_boot=50, outputs=["apex"], dt=1e-2)


# --- a horizon of more RK4 steps than can ever run is refused naming it (an OverflowError or a Numba
# typing error before) -------------------------------------------------------------------------------

HUGE_T_MAX = [1e20, 1e308]


@pytest.mark.parametrize("t_max", HUGE_T_MAX)
@pytest.mark.parametrize(
    "call",
    [
        lambda t_max: pv.solve_takeoff(t_max=t_max),
        lambda t_max: pv.takeoff_map([0.1], [0.5], t_max=t_max, search="continuation"),
        lambda t_max: pv.simulate(t_max=t_max, mode="spring"),
        lambda t_max: pv.Vaulter(80, 5.0, 9.5, math.radians(30), None).takeoff(t_max=t_max),
    ],
    ids=["solve_takeoff", "takeoff_map", "simulate", "Vaulter.takeoff"],
)
def test_a_horizon_of_too_many_steps_is_refused_naming_t_max(call, t_max):
    with pytest.raises(ValueError, match="`t_max`"):
        call(t_max)


@pytest.mark.parametrize("command", [["takeoff"], ["map", "--eps", "0.1", "--theta0", "30deg"]])
def test_cli_huge_t_max_is_one_usage_line(command, capsys):
    assert cli.main([*command, "--t-max", "1e308"]) == 2
    err = capsys.readouterr().err
    assert "`t_max`" in err and "internal error" not in err and len(err.strip().splitlines()) == 1


# --- wrong types of sweep arguments are named, not raw AttributeError / TypeError ----------------------


@pytest.mark.parametrize("outputs", [None, 3, [None]])
def test_sweep_outputs_of_the_wrong_type_are_named(outputs):
    with pytest.raises(ValueError, match="`outputs`"):
        pv.sweep(EPS2, outputs=outputs)


@pytest.mark.parametrize("vaulter", ["elite-men", 3, object()])
def test_sweep_vaulter_that_is_not_a_vaulter_is_named(vaulter):
    with pytest.raises(TypeError, match="`vaulter` must be a polevault.Vaulter"):
        pv.sweep({"stiffness": [1300.0, 1500.0]}, vaulter=vaulter)


# --- work of hours or days warns with its duration before it starts (and runs nothing under -W error) -----


def _refused_by_its_warning(call):
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        with pytest.raises(RuntimeWarning, match="estimated to take"):
            call()


@pytest.mark.parametrize(
    "call",
    [
        lambda: pv.sweep({"eps": np.linspace(0.05, 0.2, 300), "theta0": np.linspace(0.3, 0.8, 300)}),
        lambda: pv.sweep({"eps": [0.1, 0.11]}, method="mc", n=10**12),
        lambda: pv.takeoff_map(np.linspace(0.05, 0.2, 3000), np.linspace(0.3, 0.8, 3000), search="continuation"),
        lambda: pv.takeoff_map(np.linspace(0.05, 0.2, 300), np.linspace(0.3, 0.8, 300)),
        lambda: pv.clearance_probability(1.6, method="collocation", n=10**13),  # 10**15: refused (budget)
    ],
    ids=["sweep-points", "sweep-mc-n", "map-continuation", "map-scan", "clearance-draws"],
)
def test_long_work_warns_with_its_duration_before_starting(call):
    _refused_by_its_warning(call)


def test_a_sweep_too_big_for_memory_is_refused_with_its_size():
    axis = np.linspace(0.05, 0.2, 10**4)
    with pytest.raises(ValueError, match="memory"):
        pv.sweep({"eps": axis, "theta0": np.linspace(0.3, 0.8, 10**4), "vartheta0": np.linspace(0.3, 0.5, 10**4)})


def test_map_max_iter_beyond_the_kernels_integers_is_named():
    with pytest.raises(ValueError, match="`max_iter`"):
        pv.takeoff_map([0.1], [0.5], max_iter=10**30)


@pytest.mark.parametrize("method", ["mc", "collocation"])
def test_clearance_needs_two_samples_for_a_spread(method):
    # one sample: std NaN and a binomial SE of 0 (a certainty from one vault)
    with pytest.raises(ValueError, match="`n`"):
        pv.clearance_probability(1.6, method=method, n=1)


# --- SI values whose model parameters leave the model's domain are refused naming them ------------------


@pytest.mark.parametrize(
    ("fields", "named"),
    [
        (dict(speed=9.5, plant_angle=0.5236, stiffness=1e-308), "stiffness"),  # ZeroDivisionError before
        (dict(speed=9.5, plant_angle=0.5236, stiffness=1e300), "stiffness"),  # eps 5e-298
        (dict(speed=1e308, plant_angle=0.5236, stiffness=None), "speed"),  # OverflowError before
        (dict(speed=1e308, plant_angle=None, stiffness=1500.0), "speed"),
        (dict(speed=9.5, plant_angle=0.5236, stiffness=None, pole_length=1e20), "pole_length"),  # hung before
    ],
)
def test_vaulter_outside_the_model_is_refused_naming_the_quantity(fields, named):
    fields = {"mass": 80.0, "pole_length": 5.0, **fields}
    with warnings.catch_warnings(), pytest.raises(ValueError, match=named):
        warnings.simplefilter("ignore", RuntimeWarning)  # outside the human range: warned, then refused
        pv.Vaulter(**fields).solve()


@pytest.mark.parametrize("name", ["mass", "pole_length", "g"])
def test_from_nondimensional_needs_the_si_quantities(name):
    kw = {"mass": 80.0, "pole_length": 5.0, "g": 9.81, name: None}
    with pytest.raises(ValueError, match=f"`{name}`"):
        pv.Vaulter.from_nondimensional(0.1, 0.432, 0.5236, **kw)


def test_cli_clearance_with_a_stiffness_outside_the_model_is_a_usage_error(capsys):
    argv = ["clearance", "6.8", "--method", "pm1", "--mass", "80", "--pole-length", "5", "--speed", "9.5"]
    assert cli.main([*argv, "--plant-angle", "30deg", "--stiffness", "1e-308"]) == 2
    err = capsys.readouterr().err
    assert "internal error" not in err and "stiffness" in err.splitlines()[-1]


# --- optimize: the Monte Carlo check's duration is warned before the optimisation, the profile bounded ----


def test_optimize_warns_of_a_huge_check_before_optimising(monkeypatch):
    from polevault.design import optimize

    def never(*args, **kwargs):
        raise AssertionError("the optimisation ran before the warning")

    monkeypatch.setattr(optimize.Problem, "maximise", never)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        with pytest.raises(RuntimeWarning, match="estimated to take"):
            pv.optimize_takeoff(bounds={"theta0": (0.35, 0.87)}, check_n=10**12)  # days (10**15: refused)


@pytest.mark.parametrize("points", [10**18, 10**30])
def test_optimize_profile_points_are_bounded_naming_them(points):
    # MemoryError for 6.94 EiB, and numpy's "Maximum allowed size exceeded", before
    with pytest.raises(ValueError, match="`profile_points`"):
        pv.optimize_takeoff(bounds={"theta0": (0.35, 0.87)}, check_n=0, profile_points=points)


# --- Ctrl-C while the command is still importing (a second or more on a cold or busy machine) -------------

_INTERRUPT_AT_IMPORT = """
import sys
class Stop:
    def find_spec(self, name, path=None, target=None):
        if name == "polevault.model.kernels":
            raise KeyboardInterrupt
sys.meta_path.insert(0, Stop())
sys.argv[0] = {argv0!r}
from polevault.cli import main
sys.exit(main())
"""


def _interrupted_import(argv0: str):
    import subprocess

    code = _INTERRUPT_AT_IMPORT.format(argv0=argv0)
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)


def test_ctrl_c_while_the_command_imports_is_one_line_and_130():
    done = _interrupted_import("/somewhere/bin/polevault")
    assert done.returncode == 130, done.stderr
    assert done.stderr.strip() == "polevault: interrupted"


def test_ctrl_c_while_a_library_user_imports_stays_a_keyboard_interrupt():
    done = _interrupted_import("my_script.py")
    assert done.returncode != 130 and "KeyboardInterrupt" in done.stderr


def test_a_lognormal_cv_whose_square_overflows_is_named():
    # accepted before, with numpy's "invalid value encountered in divide" as the only sign
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ValueError, match="`cv` of eps"):
            pv.Study(uncertain={"eps": pv.LogNormal(1e308)}, mode="release")


# --- a scheduler address with nothing behind it fails at once with one line ------------------------------


def _closed_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_a_closed_scheduler_port_is_reported_at_once_naming_the_option():
    pytest.importorskip("distributed")
    address = f"tcp://127.0.0.1:{_closed_port()}"
    with pytest.raises(ConnectionError, match="refused"):  # Dask: "Timed out trying to connect" after 10 s
        with distributed.connect(address, name="--scheduler"):
            pass


@pytest.mark.parametrize("command", [["sobol", "--method", "mc", "--n", "256"], ["sweep", "--grid", "eps=0.1,0.11"]])
def test_cli_closed_scheduler_port_is_one_line(command, capsys, tmp_path):
    pytest.importorskip("distributed")
    out = tmp_path / "o"
    argv = [*command, "--quiet", "--scheduler", f"tcp://127.0.0.1:{_closed_port()}", "--out", str(out)]
    assert cli.main(argv) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "refused" in err[0] and not out.exists()


# --- the environment: a thread count Numba refuses is named, in one line -----------------------------------


@pytest.mark.parametrize("threads", ["0", "-1"])
def test_numba_num_threads_below_one_is_one_line_naming_it(threads):
    import os
    import subprocess

    env = {**os.environ, "NUMBA_NUM_THREADS": threads}
    cmd = [sys.executable, "-m", "polevault", "clearance", "1.6", "--method", "pm1"]
    done = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=120)
    assert done.returncode == 2 and done.stdout == ""
    assert done.stderr.strip().splitlines() == [done.stderr.strip()] and "NUMBA_NUM_THREADS" in done.stderr
    lib = subprocess.run([sys.executable, "-c", "import polevault"], capture_output=True, text=True, env=env)
    assert lib.returncode != 0 and "ValueError: the environment variable NUMBA_NUM_THREADS" in lib.stderr


@pytest.mark.parametrize(
    "argv",
    [["map", "--eps", "0.1:0.2:1e9", "--theta0", "30deg"], ["sweep", "--grid", "eps=0.1:0.2:1e9", "--quiet"]],
    ids=["map", "sweep"],
)
def test_cli_axis_of_a_billion_points_is_refused_before_it_is_built(argv, capsys):
    # np.linspace allocated 8 GB (and the sweep a list of 1e9 floats) before any size check
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert "at most" in err and len(err.strip().splitlines()) == 1


# --- pint quantities of the wrong dimension are named ---------------------------------------------------


@pytest.mark.parametrize(
    ("kwargs", "named"),
    [
        (lambda u: dict(stiffness=[1500 * u.m], plant_angle=[0.5], mass=80, pole_length=5.0), "`stiffness`"),
        (
            lambda u: dict(stiffness=[1500.0], plant_angle=[0.5], mass=80 * u.m, pole_length=5.0),
            "`mass` must be a quantity in kg",
        ),
    ],
    ids=["stiffness-in-metres", "mass-in-metres"],
)
def test_takeoff_map_names_a_quantity_of_the_wrong_unit(kwargs, named):
    pint = pytest.importorskip("pint")
    with pytest.raises(ValueError, match=named):  # pint's DimensionalityError, or "a real number", before
        pv.takeoff_map(**kwargs(pint.UnitRegistry()))


def test_takeoff_map_takes_the_athlete_in_pint_quantities_as_a_vaulter_does():
    pint = pytest.importorskip("pint")
    u = pint.UnitRegistry()
    a = pv.takeoff_map(stiffness=[1500.0], plant_angle=[0.5], mass=80 * u.kg, pole_length=500 * u.cm)
    b = pv.takeoff_map(stiffness=[1500.0], plant_angle=[0.5], mass=80.0, pole_length=5.0)
    assert a.vartheta0[0, 0] == b.vartheta0[0, 0] and a.eps[0] == pytest.approx(80 * 9.81 / (1500 * 5), rel=1e-15)


@pytest.mark.parametrize(
    "argv",
    [
        ["sobol", "--q", "3", "--outputs", "apex", "--out", ""],
        ["sweep", "--grid", "eps=0.1,0.11", "--quiet", "--out", " "],
        ["map", "--eps", "0.1", "--theta0", "30deg", "--out", ""],
        ["clearance", "1.6", "--method", "pm1", "--out", ""],
        ["optimize", "--check-n", "0", "--plot", ""],
        ["pm", "--out", ""],
    ],
    ids=["sobol", "sweep", "map", "clearance", "optimize-plot", "pm"],
)
def test_cli_empty_output_path_is_a_usage_error_not_no_output(argv, capsys):
    # `--out "$DIR"` with DIR unset computed everything and wrote nothing, exit 0
    assert cli.main(argv) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and "must be a path" in captured.err


@pytest.mark.parametrize(
    ("call", "named"),
    [
        (lambda: pv.sobol(uncertain={"eps": pv.LogNormal(1e-300)}, q=3, outputs=["apex"]), "`cv` of eps"),
        (lambda: pv.collocation(uncertain={"eps": pv.Normal(1e-17)}, q=3), "`cv` of eps"),
        (lambda: pv.Study(1e-300), "`sigma`"),
    ],
    ids=["sobol-lognormal", "collocation-normal", "study-sigma"],
)
def test_a_spread_that_rounds_away_is_named(call, named):
    # sobol: "`nodes_1d[0]` must be distinct", an argument the user never gave
    with pytest.raises(ValueError, match=named):
        call()
