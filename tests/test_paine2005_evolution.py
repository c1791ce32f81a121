"""The Paine & Tani 2005 / Tani, Nishimoto & Paine 2008 experiment 3 at quick scale."""

from __future__ import annotations

import numpy as np
import pytest

import seqbook.experiments as E
from seqbook.evolve import NetworkGenome
from seqbook.experiments import Result
from seqbook.experiments import paine2005_evolution as P


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return tmp_path_factory.mktemp("cache")


@pytest.fixture(scope="module")
def result(cache):
    return E.run("paine2005_evolution", "quick", seed=0, progress=False, cache_dir=cache)


def test_registered_and_declared(result):
    assert "paine2005_evolution" in E.EXPERIMENTS and P.DESCRIPTION
    E.check_declared(P, result)
    for c in result.claims:
        assert c["source"].startswith(P.SOURCE) or c["source"] == E.OURS, c["id"]
        assert c["criterion"]


def test_every_analysis_is_computed(result):
    m, a = result.metrics, result.arrays
    cfg = P.settings("quick")
    assert m["n_runs"] == cfg["n_runs"] and m["generations"] == cfg["generations"]
    for net in P.NETWORKS:
        assert len(m[f"goals_{net}"]) == m["n_runs"]
        assert m[f"mean_goals_{net}"] == pytest.approx(np.mean(m[f"goals_{net}"]))
        g = np.asarray(m[f"goals_{net}"], dtype=float)
        assert m[f"goals_sem_{net}"] == pytest.approx(g.std(ddof=1) / np.sqrt(g.size))
        assert a[f"best_goals_{net}"].shape == (m["n_runs"], m["generations"])
        # elitism with a deterministic fitness: the best fitness never falls
        assert np.all(np.diff(a[f"best_fitness_{net}"], axis=1) >= 0)
    f = m["bn_clamp_fractions"]
    assert f["left"] + f["right"] + f["collision"] == pytest.approx(1.0)
    n = cfg["clamp_grid"]
    assert a["clamp_map"].shape == (n, n) and set(np.unique(a["clamp_map"])) <= {"L", "R", "none"}
    assert a["tn_map"].shape == (cfg["tn_grid"],) * 2
    assert 0 <= m["tn_map_goal_fraction"] <= 1
    assert -1 <= m["decoupled_upper_correlation"] <= 1
    assert 0 <= m["pymunk_replay_agreement"] <= 1
    assert m["motor_tau_over_upper_tau"] > 0
    for net in P.NETWORKS:  # the constant-code diagnostic, one count per run
        cc = m[f"constant_code_goals_{net}"]
        assert len(cc) == m["n_runs"] and all(0 <= x <= 8 for x in cc)
        assert m[f"constant_code_runs_same_{net}"] == sum(
            a == b for a, b in zip(cc, m[f"goals_{net}"])
        )
    assert a["champion_units"].shape == (m["n_steps"] + 1, m["n_states"], 11)
    # the champion's goals are those its run reported
    from seqbook.evolve import goals_fitness

    got = [x or None for x in a["champion_goals"]]
    assert goals_fitness(got, 1, m["n_states"])[0] == m["champion_goals"]


def test_cached_rerun_gives_the_same_result(result, cache):
    assert len(list(cache.iterdir())) == 2 * result.metrics["n_runs"]  # one file per run
    again = E.run("paine2005_evolution", "quick", seed=0, progress=False, cache_dir=cache)
    assert again.metrics["goals_bottleneck"] == result.metrics["goals_bottleneck"]
    np.testing.assert_array_equal(again.arrays["tn_map"], result.arrays["tn_map"])


def test_execution_order_alternates_the_networks_and_keeps_every_task():
    order = P.execution_order(3)
    assert order == [0, 3, 1, 4, 2, 5]
    tasks = P.run_tasks("quick", 0)
    n = P.settings("quick")["n_runs"]
    assert len(tasks) == 2 * n and sorted(P.execution_order(n)) == list(range(2 * n))
    assert [t["network"] for t in (tasks[i] for i in P.execution_order(n))] == [
        "bottleneck",
        "standard",
    ] * n
    # the order does not touch the seeds: run r of network k keeps spawn_seeds' (k n + r)-th
    from seqbook import config

    assert [t["seed"] for t in tasks] == config.spawn_seeds(0, 2 * n)


def test_finished_runs_reads_a_partial_cache(result, cache, tmp_path):
    import shutil

    from seqbook.parallel import task_key

    full = P.finished_runs(cache, "quick", 0)
    n = result.metrics["n_runs"]
    assert full["finished"] == full["total"] == 2 * n and full["stale"] == 0
    for net in P.NETWORKS:
        assert full[f"goals_{net}"] == result.metrics[f"goals_{net}"]
    part = tmp_path / "part"
    shutil.copytree(cache, part)
    last = P.run_tasks("quick", 0)[-1]  # the last standard run
    (part / f"{task_key(P.evolve_run, last)}.npz").unlink()
    got = P.finished_runs(part, "quick", 0)
    assert got["finished"] == 2 * n - 1 and got["goals_standard"][-1] is None
    assert got["goals_bottleneck"] == result.metrics["goals_bottleneck"]
    assert P.finished_runs(tmp_path / "empty", "quick", 0)["finished"] == 0


def test_mutation_off_makes_no_progress():
    off = P.evolve_run("bottleneck", 5, 4, 8, n_states=4, n_steps=150, mutation_rate=0.0)
    assert np.all(off["best_fitness"] == off["best_fitness"][0])


def test_tn_purities_see_a_hierarchy_and_its_absence():
    n = 16
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    first = np.where(i < n // 2, "L", "R")  # two big halves
    third = np.where(j % 2 == 0, "L", "R")  # fine stripes
    hier = np.char.add(np.char.add(first, "L"), third)
    p1, p3, frac, c1, c3 = P.tn_purities(hier)
    assert p1 == 1.0 and p3 == 0.5 and frac == 1.0 and c1 == c3 == 0.5
    assert P.purity_gain(p1, c1) == 1.0 and P.purity_gain(p3, c3) == 0.0
    flipped = np.char.add(np.char.add(third, "L"), first)  # first turn finely mixed
    q1, q3, *_ = P.tn_purities(flipped)
    assert q1 < q3
    # an unordered map whose third turn is mostly R: high purity, but only chance
    rng = np.random.default_rng(0)
    noisy = np.char.add(np.where(rng.random((n, n)) < 0.5, "LL", "RL"),
                        np.where(rng.random((n, n)) < 0.85, "R", "L"))  # fmt: skip
    r1, r3, _, d1, d3 = P.tn_purities(noisy)
    assert r3 > r1 and abs(P.purity_gain(r3, d3)) < 0.2 and abs(P.purity_gain(r1, d1)) < 0.35
    assert np.isnan(P.tn_purities(np.full((4, 4), ""))[0])


def test_decoupling_fails_when_the_upper_level_only_copies_the_sensors():
    gm = NetworkGenome("bottleneck", n_states=2)
    d = np.zeros(gm.n_genes)
    lay = gm.layout
    W = np.zeros((11, 11))
    W[5:7, 0:5] = 5.0  # bottleneck follows the lower level
    W[7:11, 5:7] = 5.0  # upper level follows the bottleneck
    W_in = np.zeros((11, 8))
    W_in[0:5] = np.array([5, 5, 0, 0, -5, -5, 0, 0])  # lower level reads the sensors
    d[gm.slices["W"]] = W[lay.mask]
    d[gm.slices["W_in"]] = W_in[lay.mask_in]
    d[gm.slices["b"]] = -5.0
    d[gm.slices["log_tau"]] = 0.0  # τ = 1: no memory of its own
    d[gm.slices["task_a0"]] = 0.5
    # a robot that turns in place sweeps its sensors over the walls
    d[gm.slices["b"]][:1] = 3.0
    out = P.decoupling(gm, d[None], 200)
    assert out["corr"] < P.DECOUPLED_MIN or np.isnan(out["corr"])


def _metrics(**kw):
    m = {"n_runs": 4, "mean_goals_bottleneck": 5.0, "mean_goals_standard": 2.0,
         "runs_5plus_bottleneck": 3, "runs_5plus_standard": 1, "motor_tau_over_upper_tau": 0.1,
         "motor_tau_over_upper_tau_runs": 3,
         "bn_clamp_fractions": {"left": 0.4, "right": 0.4, "collision": 0.2},
         "tn_map_first_turn_purity": 0.9, "tn_map_third_turn_purity": 0.6,
         "tn_map_first_turn_chance": 0.5, "tn_map_third_turn_chance": 0.5,
         "decoupled_upper_correlation": 0.95, "pymunk_replay_agreement": 1.0}  # fmt: skip
    m.update(kw)
    res = Result(metrics=m)
    P._add_claims(res)
    return res


def test_claims_hold_and_fail_by_their_criteria():
    assert _metrics().all_hold
    broken = {
        "bottleneck_more_goals": {"mean_goals_standard": 5.0},
        "bottleneck_more_5plus_runs": {"runs_5plus_standard": 3},
        "motor_tau_fast": {"motor_tau_over_upper_tau": 1.0},
        "bn_clamp_regions": {"bn_clamp_fractions": {"left": 0.9, "right": 0.0, "collision": 0.1}},
        "tn_map_hierarchical": {"tn_map_third_turn_purity": 0.95},
        "tn_map_hierarchical_weak": {
            "tn_map_first_turn_purity": 0.6,
            "tn_map_third_turn_purity": 0.5,
        },
        "decoupled_plan": {"decoupled_upper_correlation": 0.5},
        "pymunk_replay": {"pymunk_replay_agreement": 0.8},
    }
    assert {k.removesuffix("_weak") for k in broken} == set(P.CLAIMS)
    for key, kw in broken.items():
        cid = key.removesuffix("_weak")
        res = _metrics(**kw)
        assert not res.claim(cid)["holds"], cid
        assert all(c["holds"] for c in res.claims if c["id"] != cid), cid


# ------------------------------------------------------------------ the chapter's exercises
def _check_07_4(result, target):
    from seqbook.exercises import check

    tm, tg = result.arrays["tn_map"], result.arrays["tn_grid"]
    i, j = np.argwhere(tm == target)[0]
    assert check("07.4", (tg[i], tg[j]), quiet=True).ok
    other = np.argwhere((tm != target) & (tm != ""))
    if other.size:
        i, j = other[0]
        out = check("07.4", (tg[i], tg[j]), quiet=True)
        assert not out.ok and target not in out.message


def _champion_result():
    """A Result around a champion that reaches 5 goals (run 0 of the earlier 4-run book scale,
    seed 0; its genome stored in tests/data), with small clamp and task-neuron maps computed
    here. It was evolved in the straight-corridor maze, so its maps are computed there and its
    Result says so (the checks act in the result's maze)."""
    from pathlib import Path

    g = np.load(Path(__file__).parent / "data" / "paine2005_book_champion.npz")["genome"]
    gm = NetworkGenome("bottleneck", n_states=8)
    res = Result()
    res.metrics.update(n_states=8, n_steps=350, maze="plain")
    plain = P.maze_of("plain")
    grid_c, grid_t = np.linspace(0.02, 0.98, 7), np.linspace(0.05, 0.95, 8)
    res.arrays.update(champion_genome=g, clamp_grid=grid_c, tn_grid=grid_t,
                      clamp_map=P.clamp_map(gm, g[None], grid_c, 350, plain),
                      tn_map=P.tn_map(gm, g[None], grid_t, 350, plain))  # fmt: skip
    return res


def test_exercises_with_a_champion_that_reaches_goals():
    from seqbook.evolve import run_episodes
    from seqbook.exercises import ch07

    res = _champion_result()
    ch07._STATE.clear()
    ch07.use(res)
    goals = run_episodes(NetworkGenome("bottleneck").controllers(res.arrays["champion_genome"][None]),
                         350).goals  # fmt: skip
    assert len({x for x in goals if x}) == 5  # the stored champion still reaches its 5 goals
    target = ch07.target_goal()
    assert target is not None and (res.arrays["tn_map"] == target).any()
    _check_07_4(res, target)
    ch07._STATE.clear()


def test_exercise_checks(result):
    from seqbook.exercises import ch07, check, get
    from seqbook.robots.controllers import bottleneck_layout

    ch07._STATE.clear()
    with pytest.raises(TypeError):
        ch07.use("not a result")
    assert check("07.3", [0.5, 0.5], quiet=True).status == "failed"  # no result handed over
    ch07.use(result)
    lay = bottleneck_layout()
    n = int(lay.mask.sum() + lay.mask_in.sum() + 2 * 11 + 16)
    assert check("07.1", n, quiet=True).ok
    for wrong in (11 * 11 + 11 * 8 + 22 + 16, n - 16, n - 11, n + 1):
        out = check("07.1", wrong, quiet=True)
        assert not out.ok and str(n) not in out.message
    # 07.3 / 07.4: judged by running the champion
    cm, grid = result.arrays["clamp_map"], result.arrays["clamp_grid"]
    for side, ok in (("R", True), ("L", False), ("none", False)):
        hit = np.argwhere(cm == side)
        if hit.size:
            i, j = hit[0]
            assert check("07.3", (grid[i], grid[j]), quiet=True).ok is ok, side
    tm = result.arrays["tn_map"]
    target = ch07.target_goal()
    if target is None:  # a quick-scale champion may crash on every route
        assert not (tm != "").any()
        out = check("07.4", (0.5, 0.5), quiet=True)
        assert not out.ok and "book scale" in out.message
    else:
        _check_07_4(result, target)
    with pytest.raises(ValueError):
        ch07._pair([0.5, 1.5], "x")
    assert check("07.5", "b", quiet=True).ok and not check("07.5", "a", quiet=True).ok
    assert check("07.6", "c", quiet=True).ok and not check("07.6", "d", quiet=True).ok
    assert (
        check("07.7", {"LLL", "RRR"}, quiet=True).ok
        and check("07.7", ["rrr", "lll"], quiet=True).ok
    )
    for wrong in ({"LLL"}, {"LLL", "LRL", "RRR"}, set(), "LLL", {"LLX"}):
        assert not check("07.7", wrong, quiet=True).ok, wrong
    assert "LRL" in check("07.7", {"LLL", "LRL", "RRR"}, quiet=True).message
    assert get("07.2").section == "The genetic algorithm"


def test_exercise_mutation_check_names_the_slip():
    from seqbook.exercises import ch07, check

    off, on = ch07._rise(0.0), ch07._rise(0.2)
    assert off == 0.0
    assert check("07.2", (off, on), quiet=True).ok
    out = check("07.2", (0.5, on), quiet=True)
    assert not out.ok and "selection only copies" in out.message
    assert not check("07.2", (off, on + 1), quiet=True).ok


def test_every_hint_points_to_a_section_of_the_chapter():
    import json
    from pathlib import Path

    from seqbook import exercises

    nb = Path(__file__).resolve().parents[1] / "chapters" / "07_evolving_a_hierarchy.ipynb"
    heads = [
        line.lstrip("#").strip()
        for cell in json.loads(nb.read_text())["cells"]
        if cell["cell_type"] == "markdown"
        for line in "".join(cell["source"]).splitlines()
        if line.startswith("#")
    ]
    ids = exercises.registered(7)
    assert len(ids) >= 5
    for ex_id in ids:
        assert any(exercises.get(ex_id).section in h for h in heads), ex_id


def test_the_as_is_variant_is_the_experiments_run_and_each_variant_sets_its_condition():
    seed = P.run_tasks("quick")[0]["seed"]
    ref = P.evolve_run("bottleneck", seed, 3, 8)
    got = P.evolve_run("bottleneck", seed, 3, 8, variant="as_is")
    assert got["goals"] == ref["goals"] and np.array_equal(got["best_genome"], ref["best_genome"])
    gm = NetworkGenome("standard", n_states=8)
    base = P.variant_fitness(gm)
    assert not base.constant_task and P.variant_fitness(gm, "constant_task").constant_task
    narrow, short = P.variant_fitness(gm, "narrow"), P.variant_fitness(gm, "short_range")
    assert not np.array_equal(narrow.maze.walls, base.maze.walls)
    assert narrow.maze.robot.sensor_range == base.maze.robot.sensor_range
    assert np.array_equal(short.maze.walls, base.maze.walls)
    assert short.maze.robot.sensor_range == 0.05 != base.maze.robot.sensor_range
    assert 0 <= P.evolve_run("standard", seed, 2, 6, variant="narrow")["goals"] <= 8
    with pytest.raises(ValueError, match="variant"):
        P.variant_fitness(gm, "wide")


def test_variants_combine_and_the_noisy_one_judges_reliable_goals_on_fresh_noise():
    gm = NetworkGenome("standard", n_states=8)
    both = P.variant_fitness(gm, "constant_task+noisy", seed=4)
    assert both.constant_task and both.sensor_noise == P.NOISY_SD > 0
    assert both.repeats == P.NOISY_REPEATS > 1
    assert P.variant_fitness(gm).sensor_noise == 0 and P.variant_fitness(gm).repeats == 1
    for bad in ("as_is+noisy", "noisy+noisy", "noisy+wide"):
        with pytest.raises(ValueError, match="variant"):
            P.variant_fitness(gm, bad)
    seed = P.run_tasks("quick")[0]["seed"]
    r = P.evolve_run("standard", seed, 2, 4, variant="noisy")
    assert 0 <= r["goals"] <= 8 and r["best_goals"].shape == (2,)
    # the reactive navigator (a diagnostic) runs with its code held
    r = P.evolve_run("reactive", seed, 2, 4, variant="constant_task")
    assert 0 <= r["goals"] <= 8


def test_junction_arrivals_read_the_pose_before_each_junction():
    from seqbook.robots.mobile import make_maze

    m = make_maze()
    y = np.linspace(0.0, 0.55, 12)  # up the trunk 2 cm right of its axis, heading 5° left
    poses = np.stack([np.full_like(y, 0.02), y, np.full_like(y, np.pi / 2 + np.radians(5))], 1)
    (rows,) = P.junction_arrivals(m, poses[:, None, :])
    assert len(rows) == 1
    k, t, lat, head = rows[0]
    assert k == 0 and m.junctions[0][1] - y[t] <= P.ARRIVAL_BEFORE < m.junctions[0][1] - y[t - 1]
    assert np.isclose(lat, -0.02) and np.isclose(head, np.radians(5))
    assert P.junction_arrivals(m, poses[:, None, :], stopped=np.array([t])) == [[]]
    with pytest.raises(ValueError, match="H-tree"):
        P.junction_arrivals(
            m.__class__(**{**m.__dict__, "junctions": m.junctions[:3]}), poses[:, None]
        )


def test_the_experiment_runs_in_its_maze_and_the_maze_is_part_of_each_task(result):
    # quick runs in its own maze (its short runs reach no goal in the funnels), book and paper
    # in the experiment's
    assert result.metrics["maze"] == P.QUICK_MAZE == P.settings("quick")["maze"]
    assert all(t["maze"] == P.QUICK_MAZE for t in P.run_tasks("quick"))
    for scale in ("book", "paper"):
        assert P.settings(scale)["maze"] == P.MAZE
        assert all(t["maze"] == P.MAZE for t in P.run_tasks(scale))
    assert P.settings("book")["n_steps"] == P.MAZES[P.MAZE][1]
    funnel, plain = P.maze_of("funnel"), P.maze_of("plain")
    assert np.array_equal(funnel.maze.free, P.maze_of("funnel").maze.free)
    assert len(funnel.walls) == len(P.maze_of("funnel").walls) > len(plain.walls)
    assert P.maze_of().walls.shape == P.maze_of(P.MAZE).walls.shape
    # the screens' conditions keep the maze they are given
    gm = NetworkGenome("standard", n_states=8)
    nf = P.variant_fitness(gm, "narrow", maze="funnel")
    assert nf.maze.maze.home_area[2] == pytest.approx(0.1) and len(nf.maze.walls) == len(
        funnel.walls
    )
    # a run's maze changes what it evolves: same seed, plain vs funnel
    seed = P.run_tasks("quick")[0]["seed"]
    a = P.evolve_run("bottleneck", seed, 2, 6, maze="plain")
    b = P.evolve_run("bottleneck", seed, 2, 6, maze="funnel")
    assert not np.array_equal(a["best_fitness"], b["best_fitness"])
    with pytest.raises(ValueError, match="maze"):
        P.maze_of("spiral")


def test_task_state_spread_is_zero_when_the_code_cannot_reach_the_wheels():
    # standard network: the motor neurons read only the two task neurons; the robot drives
    # forward, steered left or right by its code. With those weights cut, every code drives
    # the same path (spread exactly 0); with them, the codes part
    gm = NetworkGenome("standard", n_states=4)
    lay = gm.layout
    d = np.zeros(gm.n_genes)
    W = np.zeros((9, 9))
    W[0, 7], W[1, 8] = 4.0, 4.0  # task neuron 7 drives the left wheel, 8 the right
    d[gm.slices["b"]] = 0.0
    d[gm.slices["log_tau"]] = np.log(50.0)  # slow: the code is held for the whole run
    d[gm.slices["task_a0"]] = np.array([0.2, 0.8, 0.8, 0.2, 0.5, 0.5, 0.9, 0.9])
    d[gm.slices["b"]][:2] = -2.0
    d[gm.slices["W"]] = W[lay.mask]
    maze = P.maze_of("plain")
    coded = P.task_state_spread(gm, d, step=15, maze=maze)
    cut = d.copy()
    cut[gm.slices["W"]] = 0.0
    blind = P.task_state_spread(gm, cut, step=15, maze=maze)
    assert coded.shape == blind.shape == (1,)
    assert blind[0] == 0.0 and coded[0] > 0.01
    both = P.task_state_spread(gm, np.stack([d, cut]), step=15, maze=maze)
    assert np.allclose(both, [coded[0], 0.0])
    with pytest.raises(ValueError, match="step"):
        P.task_state_spread(gm, d, step=0)
