"""seqbook.evolve: the GA's operators, the genome → controller map and the maze fitness."""

from __future__ import annotations

import numpy as np
import pytest

from seqbook.evolve import (
    GA,
    Fitness,
    NetworkGenome,
    evolve,
    first_turn,
    goals_fitness,
    progress,
    pymunk_episodes,
    reliable_goals,
    run_episodes,
    stop_at_collision,
    task_code_controllers,
)
from seqbook.evolve.navigation import RANGES, REACTIVE_TAU, reactive_layout
from seqbook.robots.controllers import Layout, bottleneck_layout
from seqbook.robots.mobile import make_maze
from seqbook.robots.mobile_batch import BatchMaze


def sphere(g):
    return -np.sum(g**2, axis=1)


def _ga(**kw):
    return GA(np.full(4, -5.0), np.full(4, 5.0), population=20, **kw)


def test_ga_improves_and_elitism_keeps_the_best():
    out = evolve(sphere, _ga(), 30, seed=1)
    assert np.all(np.diff(out.best_fitness) >= 0)
    assert out.best_fitness[-1] > out.best_fitness[0] + 1.0
    assert out.best_genomes.shape == (30, 4) and out.genomes.shape == (20, 4)
    np.testing.assert_array_equal(out.best_genome, out.best_genomes[-1])


def test_mutation_off_means_no_progress():
    ga = _ga(mutation_rate=0.0)
    rng = np.random.default_rng(3)
    init = ga.initial(rng)
    out = evolve(sphere, ga, 25, seed=3, initial=init)
    # selection only copies genomes of the first generation: the best never improves
    assert np.all(out.best_fitness == out.best_fitness[0])
    assert all(any(np.array_equal(row, r0) for r0 in init) for row in out.genomes)
    # the same run with mutation does improve
    assert evolve(sphere, _ga(), 25, seed=3, initial=init).best_fitness[-1] > out.best_fitness[0]


def test_no_selection_pressure_and_no_elite_do_not_keep_the_best():
    # tournament of 1 = random parents; without elitism the best of a generation can be lost
    out = evolve(sphere, _ga(tournament=1, elite=0), 30, seed=0)
    assert np.any(np.diff(out.best_fitness) < 0)


def test_ga_is_seeded_and_ranges_hold():
    a = evolve(sphere, _ga(mutation_scale=0.5), 10, seed=7)
    b = evolve(sphere, _ga(mutation_scale=0.5), 10, seed=7)
    np.testing.assert_array_equal(a.genomes, b.genomes)
    assert a.genomes.min() >= -5.0 and a.genomes.max() <= 5.0
    c = evolve(sphere, _ga(mutation_scale=0.5), 10, seed=8)
    assert not np.array_equal(a.genomes, c.genomes)


def test_crossover_mixes_parents():
    ga = GA(np.zeros(6), np.ones(6), population=10, elite=0, mutation_rate=0.0, crossover=1.0)
    g = np.concatenate([np.zeros((5, 6)), np.ones((5, 6))])
    kids = ga.next_generation(g + 0.0, np.arange(10.0), np.random.default_rng(0))
    assert np.any((kids.min(1) == 0) & (kids.max(1) == 1))  # a child of a 0-parent and a 1-parent


@pytest.mark.parametrize(
    "kw, err",
    [({"population": 1}, ValueError), ({"elite": 80}, ValueError), ({"tournament": 0}, ValueError),
     ({"mutation_rate": 1.5}, ValueError), ({"mutation_scale": -1}, ValueError),
     ({"population": 2.5}, TypeError)],
)  # fmt: skip
def test_ga_bad_options(kw, err):
    with pytest.raises(err):
        GA(np.zeros(2), np.ones(2), **kw)


def test_ga_bad_ranges_and_fitness():
    with pytest.raises(ValueError, match="high > low"):
        GA(np.ones(2), np.ones(2))
    ga = _ga()
    with pytest.raises(ValueError, match="fitness returned shape"):
        evolve(lambda g: np.zeros(3), ga, 2)
    with pytest.raises(ValueError, match="generations"):
        evolve(sphere, ga, 0)
    with pytest.raises(TypeError, match="GA"):
        evolve(sphere, "ga", 2)


# ------------------------------------------------------------------ genomes and controllers
def test_genome_sizes_follow_the_masks():
    b, s = NetworkGenome("bottleneck"), NetworkGenome("standard")
    lay = bottleneck_layout()
    assert b.n_genes == lay.mask.sum() + lay.mask_in.sum() + 2 * 11 + 8 * 2
    assert s.n_genes == 81 + 72 + 2 * 9 + 8 * 2
    assert b.n_genes < s.n_genes + 40  # fewer weights per neuron
    with pytest.raises(ValueError, match="network"):
        NetworkGenome("pyramid")


def test_decode_and_controllers():
    gm = NetworkGenome("bottleneck", n_states=3)
    rng = np.random.default_rng(0)
    g = gm.low + (gm.high - gm.low) * rng.random((2, gm.n_genes))
    d = gm.decode(g)
    lay = gm.layout
    assert np.all(d["W"][:, ~lay.mask] == 0) and np.all(d["W_in"][:, ~lay.mask_in] == 0)
    assert d["tau"].min() >= 1.0 and d["tau"].max() <= 100.0
    c = gm.controllers(g)
    assert c.batch == 6
    # individual-major, task potentials = logit of the genome's activations
    a0 = d["task_a0"]
    np.testing.assert_allclose(c.units("task")[4], a0[1, 1])
    np.testing.assert_array_equal(c.W[3], d["W"][1])
    assert np.all(c.units()[:, 2:7] == 0.5)  # the other neurons start at potential 0
    with pytest.raises(ValueError, match="genomes must have shape"):
        gm.decode(np.zeros((2, 3)))
    with pytest.raises(ValueError, match=r"\(0, 1\)"):
        gm.controllers(g, task_a0=np.ones((2, 1, 2)))


def _bottleneck_upper_vs_sensors(layout):
    gm = NetworkGenome(layout, n_states=1)
    rng = np.random.default_rng(1)
    g = gm.low + (gm.high - gm.low) * rng.random((1, gm.n_genes))
    runs = []
    for k in range(2):
        c = gm.controllers(g)
        c.clamp("bottleneck", [0.3, 0.7])
        s = np.random.default_rng(10 + k).random((40, 1, 8))
        up = []
        for t in range(40):
            c(s[t])
            up.append(c.units("upper")[0])
        runs.append(np.array(up))
    return np.abs(runs[0] - runs[1]).max()


def test_the_bottleneck_isolates_the_upper_level_and_removing_its_masks_does_not():
    lay = bottleneck_layout()
    # clamped bottleneck: the upper level cannot hear the sensors
    assert _bottleneck_upper_vs_sensors(lay) == 0.0
    # the same groups with every connection allowed (the standard net's connectivity)
    full = Layout(lay.n_neurons, lay.n_sensors, lay.groups, np.ones_like(lay.mask),
                  np.ones_like(lay.mask_in), lay.mask_out)  # fmt: skip
    assert _bottleneck_upper_vs_sensors(full) > 1e-3
    assert NetworkGenome(full).n_genes == 11 * 11 + 11 * 8 + 22 + 16


# ------------------------------------------------------------------ episodes and fitness
def test_run_episodes_is_the_twin():
    gm = NetworkGenome("standard", n_states=2)
    g = gm.low + (gm.high - gm.low) * np.random.default_rng(2).random((3, gm.n_genes))
    maze = BatchMaze()
    ep = run_episodes(gm.controllers(g), 60, maze=maze, record_units=True, stop_on_collision=False)
    ref = maze.run(gm.controllers(g), 60, np.tile(maze.maze.home, (6, 1)))
    np.testing.assert_array_equal(ep.poses, ref["poses"])
    assert ep.units.shape == (61, 6, 9)
    np.testing.assert_array_equal(ep.collisions, ref["collisions"])
    assert np.all(ep.stopped == -1)
    # a collision ends the run: the same path up to the first contact, held from there on
    st = run_episodes(gm.controllers(g), 60, maze=maze)
    held, stop = stop_at_collision(ref["poses"], ref["in_contact"])
    np.testing.assert_array_equal(st.poses, held)
    np.testing.assert_array_equal(st.stopped, stop)
    assert (stop > 0).any()  # random networks do hit walls within 6 s
    for b in np.flatnonzero(stop > 0):
        np.testing.assert_array_equal(st.poses[: stop[b] + 1, b], ref["poses"][: stop[b] + 1, b])
        assert np.all(st.poses[stop[b] :, b] == ref["poses"][stop[b], b])
        assert not ref["in_contact"][: stop[b] - 1, b].any() and ref["in_contact"][stop[b] - 1, b]


def test_stop_at_collision_checks_shapes():
    with pytest.raises(ValueError, match="must match"):
        stop_at_collision(np.zeros((5, 2, 3)), np.zeros((5, 2), bool))


def test_collision_free_runs_are_the_same_in_pymunk_and_the_twin():
    # the cause of last session's replay disagreements: contacts (the two solvers differ at
    # corners). Runs that end at their first contact never reach that code, so the two
    # simulators must agree on every path and goal (to rounding), for wall-sliders as well
    gm = NetworkGenome("bottleneck", n_states=4)
    g = gm.low + (gm.high - gm.low) * np.random.default_rng(4).random((10, gm.n_genes))
    a = run_episodes(gm.controllers(g), 200)
    b = pymunk_episodes(gm.controllers(g), 200)
    np.testing.assert_array_equal(a.stopped, b.stopped)
    assert np.abs(a.poses - b.poses).max() < 1e-8
    assert a.goals == b.goals
    # without the rule the robots slide on along the walls and the solvers' difference shows
    c = run_episodes(gm.controllers(g), 200, stop_on_collision=False)
    d = pymunk_episodes(gm.controllers(g), 200, stop_on_collision=False)
    assert np.abs(c.poses - d.poses).max() > 1e-6


def test_progress_along_the_corridors():
    maze = make_maze()
    j = maze.junctions
    pts = np.array([maze.home[:2], j[0], j[1], j[4], [j[4][0] + 0.45 + 0.15, j[4][1]]])
    p = progress(maze, pts[None])
    # one run per point (T = 1): home 0, then 0.6, 1.8, 2.4 and the branch end 2.85 m of 2.85
    np.testing.assert_allclose(p, np.array([0.0, 0.6, 1.8, 2.4, 2.85]) / 2.85, atol=1e-12)
    # the furthest point of a path counts, not the last
    path = np.stack([maze.home[:2], j[0], maze.home[:2]])[:, None, :]
    assert progress(maze, path)[0] == pytest.approx(0.6 / 2.85)


def test_coverage_is_the_union_of_the_runs_along_the_corridors():
    from seqbook.evolve import coverage

    maze = make_maze()
    j = maze.junctions
    t = np.linspace(0, 1, 200)[:, None]
    trunk = maze.home[:2] + t * (j[0] - maze.home[:2])
    left = np.concatenate([trunk, j[0] + t * (j[1] - j[0])])
    right = np.concatenate([trunk, j[0] + t * (j[2] - j[0])])
    up = np.concatenate([trunk, np.repeat(trunk[-1:], 200, 0)])
    # individual 0: trunk + left branch, twice; individual 1: left and right; 2: the trunk only
    poses = np.stack([left, left, left, right, up, up], axis=1)
    c = coverage(maze, poses, 3, 2)
    assert c[1] > c[0] > c[2] > 0  # runs that take different branches add up; repeats do not
    # the same paths in one run each: the union of individual 1 equals the sum of its parts
    # minus the shared trunk
    one = coverage(maze, poses, 6, 1)
    assert c[1] == pytest.approx(one[2] + one[3] - one[4], abs=1e-12)
    assert coverage(maze, np.repeat(maze.home[None, None, :2], 3, 0), 1, 1)[0] > 0
    with pytest.raises(ValueError, match="shape"):
        coverage(maze, poses, 2, 2)


def test_fitness_with_the_coverage_tie_break():
    from seqbook.evolve import coverage

    gm = NetworkGenome("standard", n_states=3)
    g = gm.low + (gm.high - gm.low) * np.random.default_rng(2).random((4, gm.n_genes))
    maze = BatchMaze()
    fit = Fitness(gm, n_steps=80, shaping=0.1, maze=maze, tie_break="coverage")
    f = fit(g)
    ep = run_episodes(gm.controllers(g), 80, maze=maze)
    np.testing.assert_allclose(
        f, goals_fitness(ep.goals, 4, 3) + 0.1 * coverage(maze.maze, ep.poses, 4, 3)
    )
    with pytest.raises(ValueError, match="tie_break"):
        Fitness(gm, tie_break="depth")


def test_goals_fitness_counts_distinct_goals():
    goals = ["LLL", "LLL", None, "RRR", None, None, "LRL", "RLR"]
    np.testing.assert_array_equal(goals_fitness(goals, 2, 4), [2, 2])
    assert goals_fitness([None] * 4, 1, 4).tolist() == [0]
    with pytest.raises(ValueError):
        goals_fitness(goals, 3, 4)


def test_first_turn_and_depth_on_drawn_paths():
    maze = make_maze()
    j = maze.junctions[0]
    t = np.linspace(0, 1, 50)
    up = np.stack([np.zeros(50), j[1] * t], 1)
    left = np.concatenate([up, np.stack([-0.6 * t, np.full(50, j[1])], 1)])
    right = np.concatenate([up, np.stack([0.6 * t, np.full(50, j[1])], 1)])
    poses = np.stack([left, right, np.concatenate([up, up[-1:].repeat(50, 0)])], 1)
    assert first_turn(maze, poses).tolist() == ["L", "R", "none"]


def test_fitness_shaping_is_less_than_a_goal():
    gm = NetworkGenome("bottleneck", n_states=4)
    g = gm.low + (gm.high - gm.low) * np.random.default_rng(0).random((6, gm.n_genes))
    f0 = Fitness(gm, n_steps=120, shaping=0.0)
    f1 = Fitness(gm, n_steps=120, shaping=0.5)  # the tie-breaker: 0.5 × mean progress
    a, b = f0(g), f1(g)
    np.testing.assert_array_equal(a, f0.last)
    assert np.all((b - a >= 0) & (b - a <= 0.5)) and np.any(b > a)
    with pytest.raises(ValueError, match="shaping"):
        Fitness(gm, shaping=1.0)


def test_ranges_are_documented_values():
    assert RANGES["weight"] == (-5.0, 5.0) and RANGES["task_a0"] == (0.05, 0.95)


def test_task_code_controllers_hold_the_task_neurons_and_fitness_uses_them():
    from seqbook.evolve import task_code_controllers

    gm = NetworkGenome("standard", n_states=3)
    rng = np.random.default_rng(4)
    g = gm.low + (gm.high - gm.low) * rng.random((2, gm.n_genes))
    a0 = gm.decode(g)["task_a0"].reshape(6, 2)
    held, free = task_code_controllers(gm, g), gm.controllers(g)
    s = rng.random((30, 6, 8))
    for t in range(30):
        held(s[t])
        free(s[t])
    np.testing.assert_allclose(held.units("task"), a0, atol=1e-12)
    assert np.abs(free.units("task") - a0).max() > 1e-3  # free task neurons move
    # the fitness with constant_task runs exactly these controllers
    maze = BatchMaze()
    fit = Fitness(gm, n_steps=60, shaping=0.1, maze=maze, constant_task=True)
    f = fit(g)
    ep = run_episodes(task_code_controllers(gm, g), 60, maze=maze)
    prog = progress(maze.maze, ep.poses).reshape(2, 3).mean(axis=1)
    np.testing.assert_allclose(f, goals_fitness(ep.goals, 2, 3) + 0.1 * prog)


def test_reliable_goals_need_the_same_goal_in_every_repeat():
    # P = 2 individuals, R = 2 repeats, K = 2 states (order: individual, repeat, state)
    goals = ["LLL", "RRR", "LLL", "RLR", None, "LRL", None, "LRL"]
    assert reliable_goals(goals, 2, 2, 2).tolist() == [1, 1]
    assert reliable_goals(goals, 4, 1, 2).tolist() == goals_fitness(goals, 4, 2).tolist()
    with pytest.raises(ValueError, match="expected 8"):
        reliable_goals(goals[:6], 2, 2, 2)


def test_sensor_noise_is_seeded_and_the_noisy_fitness_counts_reliable_goals():
    gm = NetworkGenome("standard", n_states=3)
    g = np.random.default_rng(1).uniform(gm.low, gm.high, (2, gm.n_genes))
    with pytest.raises(ValueError, match="rng"):
        run_episodes(gm.controllers(g), 5, sensor_noise=0.1)
    a = run_episodes(gm.controllers(g), 30, sensor_noise=0.1, rng=np.random.default_rng(3))
    b = run_episodes(gm.controllers(g), 30, sensor_noise=0.1, rng=np.random.default_rng(3))
    c = run_episodes(gm.controllers(g), 30)
    assert np.array_equal(a.poses, b.poses) and not np.array_equal(a.poses, c.poses)
    quiet = Fitness(gm, n_steps=40)
    f1 = Fitness(gm, n_steps=40, sensor_noise=0.1, repeats=3, seed=5)
    f2 = Fitness(gm, n_steps=40, sensor_noise=0.1, repeats=3, seed=5)
    assert np.array_equal(f1(g), f2(g)) and f1.last.shape == (2,)
    assert np.array_equal(Fitness(gm, n_steps=40, repeats=1)(g), quiet(g))
    with pytest.raises(ValueError, match="repeats"):
        Fitness(gm, repeats=0)
    with pytest.raises(ValueError, match="sensor_noise"):
        Fitness(gm, sensor_noise=-1.0)


def test_the_reactive_navigator_has_no_memory():
    lay = reactive_layout()
    M = lay.mask.astype(int)
    assert not np.linalg.matrix_power(M, lay.n_neurons).any()  # feed-forward: no loop
    assert not lay.mask[lay.groups["task"]].any() and not lay.mask_in[lay.groups["task"]].any()
    gm = NetworkGenome("reactive")
    g = np.random.default_rng(0).uniform(gm.low, gm.high, (2, gm.n_genes))
    assert np.all(gm.decode(g)["tau"] == REACTIVE_TAU)
    assert np.all(gm.controllers(g).tau == 1.0)
    assert NetworkGenome("standard", fixed_tau=None).fixed_tau is None
    with pytest.raises(ValueError, match="fixed_tau"):
        NetworkGenome("standard", fixed_tau=0.5)
    # held code: the wheels depend on the sensors and the code only (two steps of delay)
    c = task_code_controllers(gm, g)
    s = np.random.default_rng(2).random((c.batch, 8))
    outs = [c(s) for _ in range(4)]
    assert np.allclose(outs[2], outs[3])
