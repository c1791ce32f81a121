"""Tani, Nishimoto & Paine 2008, experiment 3 (after Paine & Tani 2005): evolving a hierarchy.

CTRNN controllers of the maze robot are evolved to reach as many of the 8 goals of a
three-level T-maze as possible from home, one run per initial state of their two task
neurons. Two networks (``seqbook.robots.controllers``): the **bottleneck** network (5 lower
neurons with the sensors and the 2 motor neurons, 2 bottleneck neurons, 4 upper neurons of
which 2 are task neurons) and the **standard** network (9 fully connected neurons, 2 of them
task neurons). What is run:

1. ``n_runs`` evolutionary runs per network (``seqbook.evolve``; each run one task of
   ``seqbook.parallel.sweep`` with its own seed from ``config.spawn_seeds``): goals reached by
   the best individual of the last generation (paper: 5.1 vs 2.3 on average, ≥ 5 goals in 14/20
   vs 6/20 runs);
2. time constants of the best bottleneck individuals: mean motor τ over mean upper τ (median
   over the runs that reached ≥ 5 goals, or over all runs when none did);
3. on the *champion* (the bottleneck run with most goals, the first such run on ties):
   - the clamp map (Fig. 17): the two bottleneck neurons clamped at every point of a grid of
     activations from the start; each run is classed by the first junction: ``left``,
     ``right``, or ``collision`` (entered neither branch: it hit a wall first — the junction's
     end wall or a side wall — or, rarely, ran out of time without a turn);
   - the task-neuron map (Fig. 18): the robot started from every point of a grid of task-neuron
     initial activations; the plane is cut into 4 × 4 cells, and the *purity* of the first
     (third) turn is the fraction of goal-reaching starts whose first (third) turn is the
     majority turn of their cell (``seqbook.analysis.purity``), compared with its chance level
     (the majority turn's share over the whole plane) as ``(purity − chance) / (1 − chance)``.
     A hierarchical map has large first-turn regions (a high gain) and fine third-turn regions
     (a lower one);
   - the decoupling test (Fig. 19): each of its task states is run intact and with the
     lower → bottleneck connections cut from the start; the Pearson correlation of the upper
     neurons' activations (all steps, neurons and goal-reaching states pooled) measures how
     much the upper level runs on its own;
   - the time courses of all neurons on one route (Fig. 16);
4. the best individual of every run of both networks replayed in the pymunk world: the fraction
   of its runs that end in the same goal (or in none) as in the numpy twin.

The task as the paper states it (§5.1): the lower level must manage "collision-free
maneuvering", and Fig. 17 counts a collision with the walls as an outcome beside the two turns.
So a wall contact **ends a run** (``seqbook.evolve.navigation.STOP_ON_COLLISION``): only the
path before it is judged, in the twin as in the pymunk replay. Last session's runs had no such
rule; the robots of both networks slid along the frictionless walls about half of the time and
reached 7 of the 8 goals alike, and the replay disagreed exactly where a robot pressed into a
corner (the twin solves a two-wall contact exactly, pymunk's iterative solver stops short).

Our choices (the papers give none): the maze's geometry (:data:`MAZES`, :data:`MAZE`: since
2026-12-18 a funnel narrows the corridor before every junction, see the last section), the GA's
operators and sizes (``seqbook.evolve.ga``),
the gene ranges, motor mapping, episode length and the fitness tie-breaker (the share of a
route covered before the run ended; ``seqbook.evolve.navigation``); the sizes per scale
(``settings``). ``quick`` (2 runs per network × 20 generations × 20 individuals since
2026-12-18; 4 × 10 before) runs in the straight-corridor maze (:data:`QUICK_MAZE`): in the
funnel maze its runs reach no goal and the chapter's figures were blank. ``book`` has the paper's 20 runs per network, each shorter and smaller than
the paper's (40 generations × 40 individuals: a tenth of its evaluations). Until this session
it had 4 runs per network, whose goal counts spread so widely (bottleneck 5, 2, 1, 5: mean
3.25 ± 0.95 s.e.; standard 3, 4, 4, 5: 4.00 ± 0.41) that the comparison of the means could not
be told from chance; one book-size run costs about 26 CPU seconds, so the paper's number of
runs fits the book's budget. ``paper`` is the paper's 20 runs × 200 generations × 80
individuals for both networks; :func:`run` alternates the two networks' runs, so a sweep that
is stopped part-way holds equally many of each (:func:`finished_runs` reads such a cache).

The world is noise-free (our choice; the paper's simulator and its sensor model are not given).
Whether noise is what makes a flat network fail was probed once (2026-12-17, outside the
experiment, not adopted): the first 4 book runs of each network evolved with Gaussian noise of
s.d. 0.05 on every proximity reading (readings lie in [0, 1]), their final champions judged on 5
fresh noisy episodes: bottleneck 1.0, 4.4, 1.0, 4.2 goals (mean 2.65), standard 4.0, 4.4, 1.4,
1.0 (mean 2.7); noise-free, the same runs' champions reach 5, 2, 1, 5 and 6, 7, 5, 2. With 4 runs
per network this is weak evidence, but it shows no sign of the paper's gap.

**What makes the maze easy for the standard network?** (#16, measured 2026-12-18, like the next
section in the straight-corridor maze, ``MAZES["plain"]``, the experiment's maze until the
funnel of the last section; ``evolve_run(..., maze="plain")`` repeats any of it.) Fidelity
first, against §5.1 of the paper: the standard network's 9 neurons, the 2 task neurons among
them, all read the 8 sensors there as here; every τ is evolved there as here; the fitness is the
number of distinct goals over the evolved set of task-neuron initial states there as here (with
our tie-breaker below one goal). The paper's unit, ``τ u̇ = −u + Σ w a``, ``a = σ(u + b)``, is
ours for the shifted potential ``u + b``; the paper does not give the other neurons' initial
states (ours: potential 0), the maze's sizes, the robot's speed, sensor range or noise, the
collision rule or the trial length, so these stay documented choices and nothing was changed.
Then a screen outside the experiment, each condition evolved on the book's first seeds of each
network with the book's sizes (40 generations × 40 individuals), goals of the final best (mean ±
s.e., runs with ≥ 5 goals):

* as here (the book run, 20 runs): bottleneck 2.85 ± 0.42 (6 / 20), standard 3.30 ± 0.44
  (5 / 20);
* **task neurons held at their initial activations** for the whole run, during evolution
  (``Fitness(constant_task=True)``, :func:`~seqbook.evolve.task_code_controllers`; 20 runs):
  3.35 ± 0.39 (6 / 20) vs 3.15 ± 0.51 (6 / 20). Taking away every time course of the task
  neurons costs neither network anything: in our maze a *constant* code, fed to a network whose other neurons read
  the walls, chooses the route. Nothing forces a slow plan to unfold in the task neurons, so
  there is no fast–slow interference for the bottleneck to avoid, which is the paper's
  explanation of the standard network's failure (§5.2). Robots evolved *free* do use the time
  course of their task neurons: holding them afterwards (metrics ``constant_code_goals_*``,
  book, seed 0) drops the bottleneck runs from 2.85 to 1.45 goals (the same count in 8 / 20
  runs) and the standard runs from 3.30 to 0.50 (2 / 20). The standard network depends more on
  them, probably because its task neurons read the sensors and serve as two more neurons of
  the sensorimotor loop (not tested); and like the bottleneck network it evolves fast motor neurons beside slow
  ones without being held back (``motor_tau_over_other_tau_standard`` 0.14 at book, against
  0.13 for motor / upper τ in the bottleneck network);
* corridors 0.2 m wide (two robot diameters) instead of 0.3 (20 runs): 1.75 ± 0.35 (1 / 20) vs
  2.15 ± 0.48 (3 / 20): harder manoeuvring lowers both networks, the bottleneck as much;
* sensor range 5 cm instead of 15 (6 runs): 1.50 ± 0.62 (0 / 6) vs 2.33 ± 0.88 (2 / 6);
* sensor noise (above, 4 runs): no gap either.

None of the conditions makes the bottleneck network better than the standard one. Each run is
:func:`evolve_run` with its ``variant`` (about 10 CPU s; the screen took 15 CPU minutes, not part of the book).

**Why a constant code suffices here: the robot can tell its junctions apart.** (#16, measured
2026-12-18.) The paper's task (§5.1) has the upper level sequence the turns "without explicit
cues": at every junction the robot should sense the same thing, so that only an internal
state that changes from one junction to the next can make it turn left at one and right at
the next. Our seven junctions are geometrically alike (a corridor ending against a wall with
openings to both sides, the same width everywhere), but that is not enough. The paper's text
gives no sizes, sensor model or noise for its maze and simulator (its Fig. 14 is a picture we
do not have), so how its robot met its junctions is not known; what we can measure is whether
*ours* need a plan:

* a **purely reactive** navigator (``NetworkGenome("reactive")``,
  :func:`~seqbook.evolve.navigation.reactive_layout`: feed-forward, every τ = 1 step, so it
  has no memory at all) with its task neurons held at a constant code (``evolve_run("reactive",
  ..., variant="constant_task")``), evolved with the book's sizes on the first 10 bottleneck
  seeds, reaches 6, 6, 3, 4, 2, 5, 4, 5, 4, 6 goals: **4.50 ± 0.43**, more than either CTRNN
  at book (2.85, 3.30), 5 / 10 runs with ≥ 5 goals (105 CPU s). A reactive robot with one code
  can only ever make the same turn at two junctions it enters in the same state, so it would
  be held to LLL and RRR (2 goals) if every junction were entered alike;
* it is not: the robot does not settle on the corridor's centre line between junctions. Measured
  0.3 m before each junction's centre (before any sensor sees the opening), the 40 book
  champions (:func:`junction_arrivals`) arrive with a lateral offset of s.d. 3.6-5.1 cm and a
  heading error of s.d. 13-20° (standard; bottleneck 12° over the arrivals driven forwards —
  18 % of its arrivals are driven backwards), and the offsets differ from one junction to the
  next along one route. The reactive champion of the
  first seed, from one code, enters the first junction 0.1 cm right of centre and heading
  straight (turns left), the second 5.7 cm left of centre at −6° (turns right), the third
  2.6 cm left at −9° (right): LRR. In a noise-free world these centimetres are a perfectly
  repeatable cue, and a code that maps them onto turns picks the route with no plan;
* taking the cue away: with Gaussian noise of s.d. 0.05 on every reading and a goal counted
  only when one task state reaches it in all 3 noisy repeats (``variant="noisy"``, our choice
  of screen), the reactive navigator falls to **1.67 ± 0.21** goals (6 runs: 2, 2, 1, 2, 1, 2):
  LLL and RRR at most, as a reactive robot must (with s.d. 0.02 part of the cue survives:
  2.33 ± 0.42, runs 2, 3, 2, 2, 1, 4). But at the book's sizes neither CTRNN gets
  past that limit either: bottleneck 1.17 ± 0.17 (1, 1, 1, 2, 1, 1), standard 1.33 ± 0.21
  (1, 2, 2, 1, 1, 1), 6 runs each, 40 generations × 40, judged on fresh noise.

* the book's budget, not the noise, held them there: with the paper's sizes (200 generations ×
  80, the paper protocol's seeds of run 0, ``variant="noisy"``, judged on fresh noise; one run
  each, 250-330 CPU s a run) the bottleneck network reached 5 reliable goals, the standard
  network 4, and the **reactive navigator 4** (``"constant_task+noisy"``). So noise of s.d.
  0.05 does not take the cue away. Run 10 times with fresh noise, that reactive robot enters its
  junctions in poses set by where it is in the maze, far more than by the noise: from one code
  (route LLR in 9 of 10 repeats) it meets the first and the second junction 0.5 ± 0.8 and
  1.1 ± 1.3 cm left of centre, the third 7.7 ± 1.4 cm left; from another (RRR, 10 of 10) the
  first 4.1 ± 0.5 cm right of centre at +3°, the third 2.0 ± 1.0 cm left at −9° (mean ± s.d.
  over the repeats). After the short level-2 corridor every route reaches its third junction
  far off the centre line, so the third turn can differ from the first two with no plan.

* nor do **longer corridors**: in an H-tree twice as long (``make_maze(trunk=1.2, arms=(2.4,
  1.2, 1.2))``, 600 steps, noise-free, book sizes, the same 10 seeds) the reactive navigator
  reaches 5, 6, 6, 5, 2, 5, 3, 6, 4, 7 goals, **4.90 ± 0.48** (159 CPU s), the best run all 8.
  It does not settle there either: it keeps weaving along the corridors (its entries still lie
  up to 6-7 cm off centre and up to 26° off the axis), and where it is in its weave when it
  reaches a junction depends on the distance since the last turn and on how that turn left
  it: the robot's own oscillation serves as the memory that the task neurons were meant to be.

So the standard network's success in our maze is explained: the maze hands every controller a
cue at each junction — the pose, and the phase of its weave, in which the path delivers it
there — and the turn sequence can be read off the body rather than unfolded by the task
neurons. Neither noise nor longer or narrower corridors nor shorter sensors removes that cue.
A maze that does must hold a reactive robot with a constant code to 2 goals (LLL and RRR).

**A maze that needs a plan: a funnel before every junction.** (#16, 2026-12-18, later; the
experiment's maze since, ``MAZE = "funnel"``.) The paper's text fixes the topology (home, three
levels of T-junctions, 8 goals) and the task (§5.1: collision-free manoeuvring below, the
sequencing of the turns above, learned "without showing explicit cues"), not the geometry: Fig.
14 is a drawing without sizes, and the robot starts from "the home position" (one pose; nothing
says that its heading varies, so ours stays fixed, facing the trunk). We read "without explicit
cues" as: a junction must not tell the robot where on its route it is, and a memoryless robot
measures exactly that. So every junction is now approached through a **funnel**
(``make_maze(neck=0.13, neck_length=0.15, taper_length=0.15)``, our choice): the corridor
narrows over 0.15 m to a neck 0.13 m wide (1.5 cm between the robot and either wall) that runs
0.15 m up to the junction's side openings; on the second level the funnel fills the whole 0.3 m
straight between two junctions. The neck sets where across the corridor the robot enters the
junction, which the straight corridors left to its weave. All other sizes, the 350 steps and
the rest of the protocol are unchanged. The screen (reactive navigator, constant code, the
book's sizes, the first 10 bottleneck seeds, noise-free; ``evolve_run("reactive", ...,
variant="constant_task", maze=...)``):

* straight corridors (``"plain"``): 6, 6, 3, 4, 2, 5, 4, 5, 4, 6 goals, 4.50 ± 0.43 (above);
* **funnel**: 2, 1, 1, 1, 1, 5, 1, 1, 2, 1 goals, **1.60 ± 0.40** (187 CPU s): 9 of the 10 runs
  reach LLL and / or RRR only. The exception (5 goals) leaves the necks 0.0-1.0 cm off centre
  but with headings up to 20° off the axis that differ between junctions: the neck holds a
  disc's position, not its heading (it can turn on the spot), so a cue is left for a robot that
  finds it;
* the funnel with level-2 arms of 0.9 m (0.3 m of straight corridor before each level-2
  funnel) and 400 steps: 3, 2, 1, 1, 2, 4, 1, 1, 2, 1 goals, 1.80 ± 0.33 (183 CPU s): no better,
  not adopted.

The two CTRNNs in the funnel maze at book (seed 0, 20 runs each, 553 CPU s, 26 min wall at load
4-6): bottleneck 0.70 ± 0.21 goals (runs 1, 0, 0, 3, 1, 0, 1, 1, 1, 0, 1, 3, 1, 0, 0, 1, 0, 0, 0,
0), standard 0.55 ± 0.26 (one run 5, the rest 0-1); ≥ 5 goals 0 / 20 vs 1 / 20. The maze that
takes the cue away also makes the manoeuvring much harder: with a tenth of the paper's
evaluations most runs of both networks never bring a robot through the funnels to a goal, fewer
than the reactive navigator reaches with the same budget (1.60), so the book comparison sits at
the floor and measures manoeuvring, not planning. ``bottleneck_more_goals`` holds by 0.15 ± 0.33
goals, which is no evidence either way. Of the champion's analyses (run 3, 3 goals):
motor τ / upper τ 0.128 and the decoupling 0.954 hold, the replay is exact (1.000); the clamp
map turns left on 0.06 of the plane (the claim asks 0.1), and the task-neuron map has no first-
turn split (92 % of its goal-reaching starts make the same first turn, and its cells are no
purer than that: gain 0).

A probe at the paper's sizes in the funnel maze (200 generations × 80, the paper protocol's
seeds of run 0, one run each, 210-240 CPU s a run, 2026-12-18): bottleneck 2 goals (LLL, RLL;
with its task neurons held, 1), standard 1 (LLL), reactive navigator with a constant code 2
(LLL, LRL: a mixed route, so a faint cue is left). The seeds of run 1: bottleneck 1 goal, but
the **standard network 7** (RRL, RLR, LLL, RRR, LRR, LLR, RLL; the same 7 in pymunk; 157-167 CPU
s a run), and with its task neurons held at their initial activations only 1: it reaches its
goals through the time course of its task neurons, a plan in the paper's sense (its slowest
neurons evolved τ ≈ 21-23 steps, its motor neurons 1). So the funnel maze can be solved with a
plan at the paper's budget, and the fully connected network can evolve one. The seeds of run 2:
bottleneck 1, standard 1 (162 / 188 CPU s). Over these three runs each the bottleneck network
reaches 2, 1, 1 goals (mean 1.33) and the standard 1, 7, 1 (3.00): no sign of the paper's gap,
and too few runs for a comparison. The full ``paper`` protocol in the funnel maze (20 runs × 200
generations × 80 individuals per network, seed 0; ``python -m seqbook reproduce
paine2005_evolution --scale paper --json --cache DIR``) ran in two sittings on 2026-12-18: 31
runs from 13:48 to 15:33 UTC (≈ 194 CPU s a run), then the same command resumed the other 9 from
the cache and ran the analyses (1327 CPU s by ``/usr/bin/time``, 57 min of wall time at a load of
5-7); about 2.0 CPU-h in all. It holds 4 of 7 claims: the bottleneck network reaches **2.05 ±
0.37** goals and the standard one **2.75 ± 0.55** (mean ± s.e., 20 runs each; per run [2, 1, 1,
1, 6, 2, 1, 1, 2, 1, 1, 4, 3, 1, 1, 6, 1, 1, 4, 1] and [1, 7, 1, 2, 2, 1, 2, 1, 2, 1, 2, 1, 7, 7,
1, 1, 2, 6, 7, 1]), runs with 5 or more goals 2 / 20 vs 5 / 20 (paper 5.1 vs 2.3 and 14 / 20 vs
6 / 20): in our funnel maze the paper's gap does not reproduce at its own budget; it points the
other way, within about one standard error of the difference (0.70 ± 0.66). On the champion (run
4, bottleneck, 6 goals): motor τ / upper τ 0.048 (median over the 2 runs with ≥ 5 goals), the
task-neuron map split by the first turn (purity 0.96 against a chance of 0.82, gain 0.77) more
than by the third (gain 0.10), the decoupled upper level correlated 0.991 with the intact one,
and the pymunk replay exact (1.000) hold; the clamp map has no right-turn region (left 0.07,
right 0.00, collision 0.93). Both networks' champions use the time course of their task
neurons: held at their initial activations (``constant_code_goals_*``) the bottleneck champions
fall from 2.05 to 0.75 goals on average (the same count in 9 of 20 runs) and the standard ones
from 2.75 to 0.30 (1 of 20).

**Where the CTRNNs fail in the funnel maze, and what does not help.** (#16, session 12,
2026-12-18.) The book run's final best individuals with no goal were replayed in the twin (runs
1, 2, 5, 9, 13 of the bottleneck network, 23, 25, 26 of the standard one; the seeds reproduce
the book run's counts exactly). Every one of them passes the trunk's neck. Then three
bottleneck runs (1, 2, 9) drive all 8 task states straight out of the neck into the first
junction's end wall (stopped at step 42-43, y = 0.70-0.71 m): the neck ends where the side
openings begin, 0.25 m of travel before that wall, so the robot must turn 90° within about 12
steps at full speed, and these never evolved a turn. One (run 13) turns left and hits the far
wall of the level-1 corridor. The other four (bottleneck 5, standard 23, 25, 26) turn at the
first junction, run the level-1 corridor, turn into a level-2 branch and crash in its funnel
(x 2.5-5 cm off the branch's axis, y = 0.24-0.37 m): on the second level the funnel begins
right at the junction, so a robot enters its taper while still coming out of the turn. The
screen of session 12 (the book's first 6 seeds of each network, book sizes, goals of the final
best; the book run on the same seeds: bottleneck 1, 0, 0, 3, 1, 0 = 0.83, standard 1, 5, 1, 0,
1, 0 = 1.33):

* **80 generations × 20 individuals** (the same evaluations): bottleneck 2, 0, 0, 0, 1, 0 =
  0.50 ± 0.34, standard 1, 5, 1, 1, 0, 1 = 1.50 ± 0.72;
* **tie-breaker ``coverage``** (``Fitness(tie_break="coverage")``, :func:`seqbook.evolve.coverage`:
  the share of the corridors, in 5 cm bins, that at least one of a genome's runs entered, so a
  single run that gets further, or runs that take different branches, count in full; our choice
  for the screen): 1, 0, 0, 2, 0, 0 = 0.50 ± 0.34 vs 0, 5, 0, 1, 1, 2 = 1.50 ± 0.76;
* **mutation s.d. 0.05** of a gene's range (instead of 0.1): 2, 0, 0, 0, 0, 0 = 0.33 ± 0.33 vs
  0, 6, 0, 0, 1, 0 = 1.17 ± 0.98;
* **τ range [1, 30] steps** (instead of [1, 100]): 1, 0, 0, 0, 0, 1 = 0.33 ± 0.21 vs 1, 3, 1, 1,
  1, 0 = 1.17 ± 0.40 (the failing runs do not all lack fast motor neurons: standard run 23 has
  motor τ 1.7 and 1.4 steps, the 3-goal bottleneck run 3 has 1.8 and 89);
* **level-2 arms 0.9 m** (0.3 m of straight corridor before each level-2 funnel) and 400 steps,
  the maze that held the reactive navigator to 1.80 ± 0.33 goals last session: 2, 0, 0, 3, 1, 0
  = 1.00 ± 0.52 vs 0, 5, 1, 1, 1, 1 = 1.50 ± 0.72 (+0.17 for each network, well inside the
  runs' spread; the three bottleneck runs that never turn at the first junction do not care);
* **a wider neck, 0.15 m** (2.5 cm beside the robot), screened first with the reactive
  navigator and a constant code (the screen's rule: held to ≤ 2 goals): 4, 4, 1, 2 goals on
  the first 4 seeds (stopped there; 0.13 m: 2, 1, 1, 1): the cue comes back, so a wider neck is
  ruled out before the CTRNNs are tried.

None raises the goals of both networks beyond the spread of the runs, so nothing was adopted:
the experiment, its maze and its book result are those of session 11. ``evolve_run`` takes
``tie_break`` for the screen (default ``"progress"``, the experiment's). The scripts and logs
are in ``/work/lead12/h16/`` (``screen.py``, ``diag3.py``).

**Why the standard network wins at the paper's budget.** (#16, session 14, 2026-12-18; read from
the 40 cached runs of the ``paper`` protocol above, no new evolution.) Per network, over its 20
runs (final best individuals, replayed in the twin):

* final goals: bottleneck runs end at 1 / 2 / 3 / 4 / 6 goals 12 / 3 / 1 / 2 / 2 times, the
  standard runs at 1 / 2 / 6 / 7 goals 9 / 6 / 1 / 4 times;
* the first goal comes at generation 26 (median; 5-66) for the bottleneck network and 24.5
  (3-63) for the standard one; runs with a second goal by generation 50 / 100 / 199: 2 / 2 / 8
  against 3 / 7 / 11;
* every one-goal champion (12 of 12 bottleneck, 9 of 9 standard) drives all 8 task states along
  one route, ``LLL`` or ``RRR`` (6 + 6 and 5 + 4);
* the path spread over the 8 task states at step 60 (:func:`task_state_spread`, the larger
  s.d. of the robot's x and y; median): 0.02 cm in the bottleneck one-goal champions and 11.5 cm
  in the others, 0.07 and 2.1 cm in the standard ones;
* in a random first generation (200 genomes drawn as the GA draws them, the funnel maze) the
  task state moves the path by more than 1 cm by step 20 (by step 40) in 0.14 (0.26) of the
  bottleneck genomes and 0.56 (0.62) of the standard ones;
* median τ of the ≥ 4-goal champions (steps): bottleneck motor 1.1, lower 3.6, BN 13, upper
  9.0, task 14; standard motor 1.0, hidden 9.1, task 4.6.

In the bottleneck champions the two BNs are saturated (activation below 0.05 or above
0.95) during at least 75 % of the run's steps in 9 of the 12 one-goal runs and in 1 of the 8
others; their weights are not unusually large (mean ``|w|`` lower → BN 2.7 in the one-goal runs,
3.1 in the others, upper → BN 2.6 and 2.8; a uniform draw in [−5, 5] has 2.5): a BN sums about
ten such inputs, so it saturates unless evolution balances them. The task-neuron initial states
do differ across each genome's set (6-8 distinct of 8, spanning 0.6-0.9 of the activation range
in every run), and the one-goal champions do not crash at the first junction: they turn, follow
the wall, and reach one goal. The mechanism, in one paragraph: both networks find their first goal
within about 25 generations by a **reactive route** — every task state on the same path to
within a millimetre, ``LLL`` or ``RRR``, the goal a wall-follower reaches without a code.
Leaving that plateau needs a mutation through which the task state changes the path. The
standard network's task neurons drive the motor neurons directly, and in more than half of its
random genomes the code moves the path by a centimetre within 20 steps; the bottleneck network's
code reaches the wheels only through two neurons that about ten inputs drive into saturation, and
it does so in 14 % of random genomes and in none of its one-goal champions (spread ≤ 0.5 cm
at step 60). So the bottleneck runs stay on the
one-route plateau longer (2 against 7 runs with a second goal by generation 100) and more often to
the end (12 against 9 runs). The interference that the paper's explanation expects in the fully
connected network does not stop it here: its 7-goal champions evolve motor neurons of τ = 1.0 step
beside hidden neurons of τ ≈ 9 steps, in one network. In our world the bottleneck's cost — a
narrow, saturating channel between the code and the body — is paid at the start of evolution,
and its benefit, shielding slow dynamics from the fast ones, is not needed. (The difference of
the means, 0.70 ± 0.66 goals, is still within about one standard error: the mechanism explains
why the bottleneck network is not *ahead*, not that it is reliably behind.) The scripts and logs
are in ``/work/lead14/h16/`` (``analyse.py``, ``divergence.py``, ``summary.py``).

A screen at the paper's sizes (session 14; the rule, written before the runs, in
``/work/lead14/h16/RULE.md``: a change applied to both networks is adopted only if it raises the
standard network's mean by ≥ 1 goal without lowering the bottleneck's by more than 0.25, or both
by ≥ 0.5, **and** the reactive navigator with a constant code under the same change stays at
≤ 2 goals on average over 4 seeds; never judged by the gap). Runs on the paper protocol's seeds
(200 generations × 80, funnel maze; 180-200 CPU s a run, 11-14 min of wall time at a load of
5-8):

* **tie-breaker ``coverage``** (the mechanism above: the mean-progress tie-breaker rewards keeping
  every task state on one safe route, coverage rewards states that take different corridors):
  bottleneck 3, 4 goals on the seeds of runs 0, 1 (with ``progress``: 2, 1), standard 5, 7
  (1, 7) — both higher; but the reactive navigator with a constant code, under the same
  tie-breaker on the bottleneck seeds of runs 0 and 1, reaches **6 and 6 goals** (with
  ``progress``, run 0's seed: 2). A memoryless robot can only tell its junctions apart by the
  pose it arrives in, so a search that spreads the task states
  over the corridors finds that cue in the funnel maze too (the neck fixes the position, not the
  heading, session 11): the maze holds a reactive robot to ≤ 2 goals only under the
  experiment's search, and the CTRNNs' gain under coverage cannot be credited to a plan. The
  cue, measured on that 6-goal robot (run 0's seed, evolved again; every junction entry read at
  the end of its neck, 0.16 m before the junction's centre): it leaves every neck within 1.2 cm
  of the centre line but with headings from −25° to +18°, and its turns follow the heading's
  sign — at the first junction its codes arrive at +14°, +1°, +12°, −1° (turn left) and −11°,
  −24°, −6°, −9° (turn right), and at the left level-1 junction alike (−8° and −25°: right,
  +2° and −1°: left; at the right one −3° and −4° part, with the lateral offset 1.2 vs 0.2 cm).
  A constant code sets the heading through the first neck, each turn sets the next:
  the robot's body carries the route, as in the straight corridors. It
  fails the maze condition and is **not adopted**; the deadline stopped the screen after 2 runs
  per network;
* a weight range of [−10, 10] (chosen from the random-genome test above: the task state moves
  the path in 0.26 of random bottleneck genomes with it, 0.14 with ±5; standard 0.60 and 0.56)
  was not run for lack of time.
"""

from __future__ import annotations

import time

import numpy as np

from seqbook import config
from seqbook.analysis import purity
from seqbook.evolve import (
    GA,
    Fitness,
    NetworkGenome,
    evolve,
    goals_fitness,
    pymunk_goals,
    run_episodes,
)
from seqbook.experiments import OURS, Result
from seqbook.robots.mobile import TURN_STRINGS, make_maze
from seqbook.robots.mobile_batch import BatchMaze

DESCRIPTION = (
    "Tani, Nishimoto & Paine 2008 exp. 3 / Paine & Tani 2005: evolved bottleneck vs standard "
    "CTRNN in the T-maze (goals, τ, clamp map, task-neuron map, decoupling, pymunk replay)"
)
SOURCE = "Tani, Nishimoto & Paine 2008"
NETWORKS = ("bottleneck", "standard")
#: the GA (our choices; see seqbook.evolve.ga)
GA_OPTIONS = {"elite": 2, "tournament": 3, "mutation_rate": 0.2, "mutation_scale": 0.1,
              "crossover": 0.0}  # fmt: skip
#: a run counts as successful with this many goals (the paper's "5 or more")
SUCCESS_GOALS = 5
#: "much faster": the motor neurons' mean τ is below this fraction of the upper neurons'
TAU_RATIO_MAX = 0.5
#: Fig. 19 "almost unchanged" (the issue's threshold) and the replay agreement asked for
DECOUPLED_MIN, REPLAY_MIN = 0.8, 0.9
#: the mazes (``make_maze``'s keyword arguments) and their episode lengths (steps): ``"plain"``, the
#: H-tree with straight corridors of the runs until 2026-12-18; ``"funnel"``, the same H-tree with
#: every junction approached through a funnel (the corridor narrows over 0.15 m to a neck 0.13 m
#: wide, 1.5 cm beside the robot on either side, which runs 0.15 m up to the junction's side
#: openings; our choice, see the module docstring)
MAZES = {
    "plain": ({}, 350),
    "funnel": ({"neck": 0.13, "neck_length": 0.15, "taper_length": 0.15}, 350),
}  # fmt: skip
#: the experiment's maze (a key of :data:`MAZES`)
MAZE = "funnel"
#: the maze of the ``quick`` scale (our choice, 2026-12-18): its 2 runs per network of 20
#: generations × 20 individuals reach no goal in the funnel maze (measured: 0, 0 and 0, 0; at
#: the earlier 4 × 10, 0 everywhere), so every figure of the chapter would be blank; in the
#: straight corridors they reach 3, 0 and 0, 1 goals (about 11 CPU s), so the figures show a
#: champion with routes. ``book`` and ``paper`` run in :data:`MAZE`
QUICK_MAZE = "plain"


def maze_of(name: str | None = None, width: float | None = None, robot=None) -> BatchMaze:
    """The numpy twin of maze ``name`` of :data:`MAZES` (default :data:`MAZE`); ``width`` replaces
    the corridor width, ``robot`` the ``RobotSpec``."""
    name = MAZE if name is None else name
    if name not in MAZES:
        raise ValueError(f"maze must be one of {tuple(MAZES)}, got {name!r}")
    kw = dict(MAZES[name][0])
    if width is not None:
        kw["width"] = width
    return BatchMaze(make_maze(**kw), robot=robot)


#: coarse cells of the task-neuron plane for the purities
TN_CELLS = 4
#: "grossly clustered by the first turn" (§5.2): the first turn's purity gain over chance
#: is at least this (our reading: half-way from chance to a perfect split)
TN_GAIN_MIN = 0.5

METRICS: tuple[str, ...] = (
    "scale",
    "n_runs",
    "generations",
    "population",
    "n_states",
    "n_steps",
    "maze",
    "mean_goals_bottleneck",
    "mean_goals_standard",
    "goals_sem_bottleneck",
    "goals_sem_standard",
    "goals_bottleneck",
    "goals_standard",
    "runs_5plus_bottleneck",
    "runs_5plus_standard",
    "motor_tau_over_upper_tau",
    "motor_tau_over_upper_tau_runs",
    "motor_tau_over_other_tau_standard",
    "champion_run",
    "champion_goals",
    "bn_clamp_fractions",
    "tn_map_first_turn_purity",
    "tn_map_third_turn_purity",
    "tn_map_first_turn_chance",
    "tn_map_third_turn_chance",
    "tn_map_goal_fraction",
    "decoupled_upper_correlation",
    "pymunk_replay_agreement",
    "pymunk_replay_same_goal_sets",
    "constant_code_goals_bottleneck",
    "constant_code_goals_standard",
    "constant_code_runs_same_bottleneck",
    "constant_code_runs_same_standard",
    "evolution_seconds",
    "seconds",
)

CLAIMS: tuple[str, ...] = (
    "bottleneck_more_goals",
    "bottleneck_more_5plus_runs",
    "motor_tau_fast",
    "bn_clamp_regions",
    "tn_map_hierarchical",
    "decoupled_plan",
    "pymunk_replay",
)


def settings(scale: str) -> dict:
    """The sizes that change with the scale."""
    config.check_scale(scale)
    maze = config.by_scale(QUICK_MAZE, MAZE, MAZE, scale)
    return {
        "n_runs": config.by_scale(2, 20, 20, scale),
        "generations": config.by_scale(20, 40, 200, scale),
        "population": config.by_scale(20, 40, 80, scale),
        "n_states": 8,
        "n_steps": MAZES[maze][1],
        "maze": maze,
        "clamp_grid": config.by_scale(6, 21, 41, scale),
        "tn_grid": config.by_scale(8, 24, 48, scale),
        "shaping": 0.1,
    }


def evolve_run(network: str, seed: int, generations: int, population: int, n_states: int = 8,
               n_steps: int = 350, shaping: float = 0.1, mutation_rate: float = 0.2,
               variant: str = "as_is", maze: str = "plain",
               tie_break: str = "progress") -> dict:  # fmt: skip
    """One evolutionary run (a task of ``seqbook.parallel.sweep``); ``variant`` one of
    :data:`VARIANTS` (:func:`variant_fitness`; the experiment's runs are ``"as_is"``), ``maze``
    a key of :data:`MAZES` (the experiment's tasks give :data:`MAZE`; the default ``"plain"``
    keeps the screens and exercises of earlier sessions as they were measured).

    Returns a dict of arrays: ``best_fitness``, ``mean_fitness`` (per generation, with the
    tie-breaker), ``best_goals``, ``mean_goals`` (distinct goals, per generation), the final
    ``best_genome`` and its ``goals``."""
    genome = NetworkGenome(network, n_states=n_states)
    fit = variant_fitness(genome, variant, n_steps=n_steps, shaping=shaping, seed=seed,
                          maze=maze, tie_break=tie_break)  # fmt: skip
    ga = GA(genome.low, genome.high, population=population,
            **{**GA_OPTIONS, "mutation_rate": mutation_rate})  # fmt: skip
    best_goals, mean_goals = [], []

    def fitness(g):
        f = fit(g)
        best_goals.append(int(fit.last[int(np.argmax(f))]))
        mean_goals.append(float(fit.last.mean()))
        return f

    out = evolve(fitness, ga, generations, seed=seed)
    goals = int(best_goals[-1])
    if fit.sensor_noise > 0:  # judged again on fresh noise (the last best was selected on its own)
        test = variant_fitness(genome, variant, n_steps=n_steps, shaping=shaping, seed=seed + 1,
                               maze=maze, tie_break=tie_break)  # fmt: skip
        test(out.best_genome[None])
        goals = int(test.last[0])
    return {
        "best_fitness": out.best_fitness,
        "mean_fitness": out.mean_fitness,
        "best_goals": np.asarray(best_goals),
        "mean_goals": np.asarray(mean_goals),
        "best_genome": out.best_genome,
        "goals": goals,
    }


#: the conditions of the screens in the module docstring (:func:`variant_fitness`); a variant is
#: one of them or several joined by "+" (e.g. ``"constant_task+noisy"``)
VARIANTS = ("as_is", "constant_task", "narrow", "short_range", "noisy")
#: the ``noisy`` screen: s.d. of the Gaussian noise on every proximity reading (readings lie in
#: [0, 1]) and the noisy repeats of each task state over which a goal must be reached every
#: time to count (our choices for the screen, not the experiment's)
NOISY_SD, NOISY_REPEATS = 0.05, 3


def variant_fitness(genome: NetworkGenome, variant: str = "as_is", n_steps: int = 350,
                    shaping: float = 0.1, seed: int = 0, maze: str = "plain",
                    tie_break: str = "progress") -> Fitness:  # fmt: skip
    """The fitness of one condition of the screens: ``"as_is"`` (the experiment's),
    ``"constant_task"`` (task neurons held at their initial activations), ``"narrow"``
    (corridors 0.2 m instead of 0.3), ``"short_range"`` (sensor range 5 cm instead of 15),
    ``"noisy"`` (Gaussian noise of s.d. :data:`NOISY_SD` on every reading; a goal counts when
    one task state reaches it in all :data:`NOISY_REPEATS` noisy repeats, noise drawn from
    ``seed``); conditions joined by ``"+"`` apply together, in maze ``maze`` (of :data:`MAZES`)."""
    parts = variant.split("+") if isinstance(variant, str) else [variant]
    if not parts or any(p not in VARIANTS for p in parts) or len(set(parts)) < len(parts):
        raise ValueError(
            f"variant must be one of {VARIANTS} or several joined by '+', got {variant!r}"
        )
    if "as_is" in parts and len(parts) > 1:
        raise ValueError(f"variant 'as_is' cannot be combined, got {variant!r}")
    from seqbook.robots.mobile import RobotSpec

    bm = maze_of(maze, width=0.2 if "narrow" in parts else None,
                 robot=RobotSpec(sensor_range=0.05) if "short_range" in parts else None)  # fmt: skip
    noisy = "noisy" in parts
    return Fitness(genome, n_steps=n_steps, shaping=shaping, maze=bm,
                   constant_task="constant_task" in parts,
                   sensor_noise=NOISY_SD if noisy else 0.0,
                   repeats=NOISY_REPEATS if noisy else 1, seed=seed,
                   tie_break=tie_break)  # fmt: skip


# ------------------------------------------------------------------------------ analyses
def clamp_map(genome: NetworkGenome, g: np.ndarray, grid: np.ndarray, n_steps: int,
              maze: BatchMaze | None = None) -> np.ndarray:  # fmt: skip
    """First-junction outcome (``"L"``, ``"R"``, ``"none"``) with the bottleneck neurons
    clamped at each ``(a5, a6)`` of the ``grid`` × ``grid`` plane; shape (n, n), ``[i, j]`` for
    ``a5 = grid[i], a6 = grid[j]``."""
    n = grid.size
    a5, a6 = np.meshgrid(grid, grid, indexing="ij")
    vals = np.stack([a5.ravel(), a6.ravel()], axis=1)
    a0 = np.broadcast_to(genome.decode(g)["task_a0"][:, :1], (1, n * n, genome.task.size))
    c = genome.controllers(g, task_a0=a0)
    c.clamp("bottleneck", vals)
    return run_episodes(c, n_steps, maze=maze or maze_of()).first.reshape(n, n)


def tn_map(genome: NetworkGenome, g: np.ndarray, grid: np.ndarray, n_steps: int,
           maze: BatchMaze | None = None) -> np.ndarray:  # fmt: skip
    """Goal reached (turn string or ``""``) from each task-neuron initial state of the plane;
    shape (n, n), ``[i, j]`` for ``a_TN1 = grid[i], a_TN2 = grid[j]``."""
    n = grid.size
    t1, t2 = np.meshgrid(grid, grid, indexing="ij")
    a0 = np.stack([t1.ravel(), t2.ravel()], axis=1)[None]
    goals = run_episodes(genome.controllers(g, task_a0=a0), n_steps, maze=maze or maze_of()).goals
    return np.array([x or "" for x in goals]).reshape(n, n)


def tn_purities(goal_map: np.ndarray, cells: int = TN_CELLS) -> tuple:
    """Purities of a task-neuron map: ``(first, third, goal_fraction, first_chance,
    third_chance)``.

    ``first`` (``third``): the fraction of goal-reaching starts whose first (third) turn is the
    majority turn of their cell (of ``cells`` × ``cells``); ``*_chance``: the same with one
    cell for the whole plane (the majority turn's share), the purity of a map without any
    spatial order. ``goal_fraction``: starts that reach a goal."""
    n = goal_map.shape[0]
    idx = np.minimum(np.arange(n) * cells // n, cells - 1)
    cell = (idx[:, None] * cells + idx[None, :]).ravel()
    flat = goal_map.ravel()
    ok = flat != ""
    if ok.sum() == 0:
        nan = float("nan")
        return nan, nan, 0.0, nan, nan
    first = np.array([s[0] for s in flat[ok]])
    third = np.array([s[2] for s in flat[ok]])

    def chance(lab):
        return float(max(np.mean(lab == "L"), np.mean(lab == "R")))

    # "cluster purity": each cell consistently gets one turn
    return (float(purity(cell[ok], first).overall), float(purity(cell[ok], third).overall),
            float(ok.mean()), chance(first), chance(third))  # fmt: skip


def purity_gain(p: float, chance: float) -> float:
    """How far a purity lies from chance towards 1: ``(p − chance) / (1 − chance)`` (NaN when
    every start makes the same turn)."""
    if not (np.isfinite(p) and np.isfinite(chance)) or chance >= 1:
        return float("nan")
    return float((p - chance) / (1.0 - chance))


def decoupling(genome: NetworkGenome, g: np.ndarray, n_steps: int, maze=None,
               cut=(("lower", "bottleneck"),)) -> dict:  # fmt: skip
    """Intact vs cut runs of one bottleneck genome from each of its task states.

    Returns ``corr`` (Pearson correlation of the upper activations, pooled over the states
    that reach a goal intact; all states if none does), ``intact`` and ``cut`` Episodes."""
    maze = maze or maze_of()
    c = genome.controllers(g)
    intact = run_episodes(c, n_steps, maze=maze, record_units=True)
    lesioned = genome.controllers(g).lesioned(cut=[tuple(p) for p in cut])
    cut_ep = run_episodes(lesioned, n_steps, maze=maze, record_units=True)
    up = genome.layout.groups["upper"] if "upper" in genome.layout.groups else genome.task
    use = np.array([x is not None for x in intact.goals])
    if not use.any():
        use[:] = True
    a = intact.units[:, use][:, :, up].ravel()
    b = cut_ep.units[:, use][:, :, up].ravel()
    corr = float(np.corrcoef(a, b)[0, 1]) if a.std() > 0 and b.std() > 0 else float("nan")
    return {"corr": corr, "intact": intact, "cut": cut_ep}


def tau_ratio(genome: NetworkGenome, g: np.ndarray, other: str = "upper") -> float:
    """Mean motor τ over the mean τ of group ``other`` (``"rest"``: every non-motor neuron)."""
    tau = genome.decode(g)["tau"][0]
    motor = genome.layout.groups["motor"]
    if other == "rest":
        rest = np.setdiff1d(np.arange(genome.N), motor)
    else:
        rest = genome.layout.groups[other]
    return float(tau[motor].mean() / tau[rest].mean())


def replay(genomes: dict, runs: dict, n_steps: int, maze: BatchMaze | None = None) -> tuple:
    """Best individuals of every run replayed in pymunk: (per-start agreement, per-individual
    same-goal-set fraction, goals per network {"twin": (R, K), "pymunk": (R, K)}), in ``maze``
    (default: the experiment's)."""
    maze = maze or maze_of()
    same, sets, out = [], [], {}
    for net, gm in genomes.items():
        G = np.stack([r["best_genome"] for r in runs[net]])
        R, K = G.shape[0], gm.n_states
        twin = run_episodes(gm.controllers(G), n_steps, maze=maze).goals
        pm = pymunk_goals(gm.controllers(G), n_steps, maze=maze)
        same += [a == b for a, b in zip(twin, pm)]
        for r in range(R):
            sl = slice(r * K, (r + 1) * K)
            sets.append({x for x in twin[sl] if x} == {x for x in pm[sl] if x})
        out[net] = {
            "twin": np.array([x or "" for x in twin]).reshape(R, K),
            "pymunk": np.array([x or "" for x in pm]).reshape(R, K),
        }
    return float(np.mean(same)), float(np.mean(sets)), out


def constant_code_goals(genome: NetworkGenome, G: np.ndarray, n_steps: int,
                        maze: BatchMaze | None = None) -> np.ndarray:  # fmt: skip
    """Distinct goals each genome of ``G`` (R, n_genes) reaches when its task neurons are held
    at their initial activations for the whole run (:func:`~seqbook.evolve.task_code_controllers`):
    a constant code instead of an unfolding plan. Equal to the free count, the genome's routes
    need no time course of the task neurons."""
    fit = Fitness(genome, n_steps=n_steps, maze=maze or maze_of(), constant_task=True)
    fit(np.atleast_2d(G))
    return fit.last


#: the step at which :func:`task_state_spread` reads the paths by default: 20 steps (2 s, 0.4 m
#: at full speed) is inside the trunk, before any sensor sees the first junction (our choice)
SPREAD_STEP = 20


def task_state_spread(genome: NetworkGenome, G: np.ndarray, step: int = SPREAD_STEP,
                      maze: BatchMaze | None = None) -> np.ndarray:  # fmt: skip
    """How far the task-neuron initial state moves the robot's path: for each genome of ``G``
    (R, n_genes), its ``K`` task states are run from home and the result is the larger of the
    standard deviations (over the ``K`` runs) of the robot's x and y at step ``step``, in metres;
    shape (R,). A run that ended by a collision is read where it stopped.

    0 means that the code never reaches the wheels by then: every task state drives the same
    path, and the genome can only ever reach the goals of that one path. Run on a random first
    generation, it measures how much variation in the code's effect the GA starts from."""
    G = np.atleast_2d(np.asarray(G, dtype=float))
    if not (isinstance(step, (int, np.integer)) and step >= 1):
        raise ValueError(f"step must be a positive int, got {step!r}")
    K = genome.n_states
    ep = run_episodes(genome.controllers(G), int(step), maze=maze or maze_of())
    xy = ep.poses[int(step), :, :2].reshape(G.shape[0], K, 2)
    return xy.std(axis=1).max(axis=-1)


#: where a junction's approach is read (m before the junction's centre, along the approach):
#: the side openings start 0.15 m before it and the front sensors see the end wall from about
#: 0.05 m (our choice: just before any sensor can see the junction)
ARRIVAL_BEFORE = 0.3


def junction_arrivals(maze, poses, before: float = ARRIVAL_BEFORE, stopped=None) -> list:
    """How each run enters each junction it reaches: for run ``b`` a list of
    ``(junction, step, lateral, heading)`` in the order of the junctions, read at the first
    step at which the robot is in the corridor leading to that junction and ``before`` m or
    less short of its centre; ``lateral`` (m, left of the approach axis positive) and
    ``heading`` (rad, anticlockwise from the approach direction, in [−π, π)).

    ``maze`` is :func:`~seqbook.robots.mobile.make_maze`'s H-tree (a ``Maze`` or a
    ``BatchMaze``), ``poses`` (T + 1, B, 3); steps at or after ``stopped[b]`` (a collision
    ended the run) are not read. Two junctions entered in the same pose look the same to a
    reactive controller."""
    m = maze.maze if isinstance(maze, BatchMaze) else maze
    J, f = m.junctions, m.free
    if len(J) != 7 or len(f) != 15:
        raise ValueError("the maze is not make_maze's three-level H-tree")
    parent = [None, 0, 0, 1, 1, 2, 2]
    heads = [np.array([0.0, 1.0])] + [
        (J[k] - J[parent[k]]) / np.linalg.norm(J[k] - J[parent[k]]) for k in range(1, 7)
    ]
    P = np.asarray(poses, dtype=float)
    hw = 0.5 * (m.home_area[2] - m.home_area[0])
    T1, B = P.shape[:2]
    xy, th = P[:, :, :2], P[:, :, 2]  # (T + 1, B, 2), (T + 1, B)
    end = np.full(B, T1) if stopped is None else np.where(np.asarray(stopped) < 0, T1, stopped)
    live = np.arange(T1)[:, None] < end[None, :]  # steps before each run's collision
    first = np.full((7, B), -1)
    lateral, heading = np.zeros((7, B)), np.zeros((7, B))
    for k in range(7):  # junction k is the end of free rectangle k (trunk, then branches)
        h, rect, rel = heads[k], f[k], xy - J[k]
        along = -(rel @ h)
        lat = h[0] * rel[..., 1] - h[1] * rel[..., 0]
        inside = ((xy[..., 0] >= rect[0]) & (xy[..., 0] <= rect[2]) & (xy[..., 1] >= rect[1])
                  & (xy[..., 1] <= rect[3]))  # fmt: skip
        hit = inside & (along <= before) & (along > 0) & (np.abs(lat) < hw) & live
        t = np.argmax(hit, axis=0)  # first hit per run (0 when none: masked below)
        found = hit[t, np.arange(B)]
        first[k] = np.where(found, t, -1)
        lateral[k] = lat[t, np.arange(B)]
        err = th[t, np.arange(B)] - np.arctan2(h[1], h[0])
        heading[k] = (err + np.pi) % (2 * np.pi) - np.pi
    return [
        [(k, int(first[k, b]), float(lateral[k, b]), float(heading[k, b]))
         for k in range(7) if first[k, b] >= 0]
        for b in range(B)
    ]  # fmt: skip


def sem(x) -> float:
    """Standard error of the mean of ``x`` (sample standard deviation / √n; NaN for n < 2)."""
    x = np.asarray(x, dtype=float)
    return float(x.std(ddof=1) / np.sqrt(x.size)) if x.size > 1 else float("nan")


# ------------------------------------------------------------------------------ claims
def _add_claims(res: Result) -> None:
    m = res.metrics
    n = m["n_runs"]
    gb, gs = m["mean_goals_bottleneck"], m["mean_goals_standard"]
    eb, es = m.get("goals_sem_bottleneck", float("nan")), m.get("goals_sem_standard", float("nan"))
    res.add_claim(
        "The bottleneck network reaches more goals than the standard one on average",
        "5.1 vs 2.3 goals (mean over 20 runs)",
        f"{gb:.2f} ± {eb:.2f} vs {gs:.2f} ± {es:.2f} (mean ± s.e. over {n} runs)",
        gb > gs, id="bottleneck_more_goals", source=f"{SOURCE}, §5.2 (Paine & Tani 2005)",
        criterion=f"mean goals of the best individuals, bottleneck > standard, {n} runs each",
    )  # fmt: skip
    rb, rs = m["runs_5plus_bottleneck"], m["runs_5plus_standard"]
    res.add_claim(
        "More bottleneck runs than standard runs evolve a robot reaching 5 or more goals",
        "14/20 vs 6/20", f"{rb}/{n} vs {rs}/{n}", rb > rs, id="bottleneck_more_5plus_runs",
        source=f"{SOURCE}, §5.2 (Paine & Tani 2005)",
        criterion="runs with ≥ 5 goals, bottleneck > standard",
    )  # fmt: skip
    r = m["motor_tau_over_upper_tau"]
    res.add_claim(
        "The motor neurons evolve much faster time constants than the upper neurons",
        "motor neurons fast, upper neurons slow",
        f"median τ_motor / τ_upper = {r:.3g} over {m['motor_tau_over_upper_tau_runs']} run(s)",
        bool(r < TAU_RATIO_MAX), id="motor_tau_fast", source=f"{SOURCE}, §5.2, Fig. 16",
        criterion=f"median over runs of mean τ_motor / mean τ_upper < {TAU_RATIO_MAX}",
    )  # fmt: skip
    f = m["bn_clamp_fractions"]
    res.add_claim(
        "Clamping the two bottleneck neurons splits their plane into left-turn, right-turn and "
        "collision regions",
        "three regions (Fig. 17)",
        f"left {f['left']:.2f}, right {f['right']:.2f}, collision {f['collision']:.2f}",
        f["left"] >= 0.1 and f["right"] >= 0.1 and f["collision"] > 0, id="bn_clamp_regions",
        source=f"{SOURCE}, §5.2, Fig. 17",
        criterion="left ≥ 0.1, right ≥ 0.1 and collision > 0 of the clamped plane (champion)",
    )  # fmt: skip
    p1, p3 = m["tn_map_first_turn_purity"], m["tn_map_third_turn_purity"]
    g1 = purity_gain(p1, m["tn_map_first_turn_chance"])
    g3 = purity_gain(p3, m["tn_map_third_turn_chance"])
    res.add_claim(
        "The task-neuron initial-state plane is split first by the first turn, more finely by "
        "the later ones",
        "hierarchical partition by 1st, 2nd, 3rd turn (Fig. 18)",
        f"purity in {TN_CELLS}×{TN_CELLS} cells: first turn {p1:.2f} (chance "
        f"{m['tn_map_first_turn_chance']:.2f}, gain {g1:.2f}), third turn {p3:.2f} (chance "
        f"{m['tn_map_third_turn_chance']:.2f}, gain {g3:.2f})",
        bool(np.isfinite(g1) and np.isfinite(g3) and g1 >= TN_GAIN_MIN and g1 > g3),
        id="tn_map_hierarchical", source=f"{SOURCE}, §5.2, Fig. 18",
        criterion=f"over {TN_CELLS}×{TN_CELLS} cells, gain = (purity − chance) / (1 − chance): "
        f"first-turn gain ≥ {TN_GAIN_MIN} and > third-turn gain",
    )  # fmt: skip
    c = m["decoupled_upper_correlation"]
    res.add_claim(
        "With the lower → bottleneck links cut the upper level runs almost as before "
        "(a top-down plan)",
        "upper dynamics almost unchanged (Fig. 19)", f"correlation {c:.3f}",
        bool(np.isfinite(c) and c > DECOUPLED_MIN), id="decoupled_plan",
        source=f"{SOURCE}, §5.2, Fig. 19",
        criterion=f"Pearson correlation of upper activations, cut vs intact > {DECOUPLED_MIN}",
    )  # fmt: skip
    a = m["pymunk_replay_agreement"]
    res.add_claim(
        "The best individuals evolved in the numpy twin reach the same goals in pymunk",
        "—", f"{a:.3f} of the starts", a >= REPLAY_MIN, id="pymunk_replay", source=OURS,
        criterion=f"fraction of (run, task state) with the same goal (or none) ≥ {REPLAY_MIN}",
    )  # fmt: skip


def run_tasks(scale: str = "book", seed: int = 0) -> list[dict]:
    """The evolutionary runs of a scale as ``seqbook.parallel.sweep`` tasks of :func:`evolve_run`,
    network-major: ``n_runs`` bottleneck runs, then ``n_runs`` standard runs; run ``r`` of network
    ``k`` has seed ``config.spawn_seeds(seed, 2 n_runs)[k n_runs + r]``."""
    cfg = settings(scale)
    n = cfg["n_runs"]
    seeds = config.spawn_seeds(seed, 2 * n)
    return [
        {"network": net, "seed": seeds[k * n + r], "generations": cfg["generations"],
         "population": cfg["population"], "n_states": cfg["n_states"],
         "n_steps": cfg["n_steps"], "shaping": cfg["shaping"], "maze": cfg["maze"]}
        for k, net in enumerate(NETWORKS) for r in range(n)
    ]  # fmt: skip


def execution_order(n_runs: int) -> list[int]:
    """The order in which :func:`run` hands the tasks of :func:`run_tasks` to the sweep: the two
    networks alternate (bottleneck run 0, standard run 0, bottleneck run 1, …), so a sweep that
    is stopped part-way (the `paper` scale takes hours) has finished equally many runs of each
    network. The order does not change a task, its seed or its cache file."""
    k = len(NETWORKS)
    return [net * n_runs + r for r in range(n_runs) for net in range(k)]


def finished_runs(cache_dir, scale: str = "paper", seed: int = 0) -> dict:
    """What a (possibly unfinished) cached sweep of :func:`run` holds; reads, never computes.

    Returns ``{"finished": int, "total": int, "stale": int, "goals_bottleneck": [...],
    "goals_standard": [...]}``: the final goals of each network's finished runs by run index
    (``None`` for a run not yet in ``cache_dir``); ``stale`` counts files that are there but not
    usable: written by another version of :func:`evolve_run`, or damaged (a resumed sweep
    recomputes those). Built on :func:`seqbook.parallel.cached`."""
    from pathlib import Path

    from seqbook import parallel

    tasks = run_tasks(scale, seed)
    n = len(tasks) // len(NETWORKS)
    if Path(cache_dir).is_dir():
        values = parallel.cached(evolve_run, tasks, cache_dir)
    else:  # a sweep not begun yet
        values = [None] * len(tasks)
    got = {i: int(v["goals"]) for i, v in enumerate(values) if v is not None}
    present = {p.name for p in Path(cache_dir).glob("*.npz")}
    written = sum(f"{parallel.task_key(evolve_run, t)}.npz" in present for t in tasks)
    stale = written - len(got)
    out: dict = {"finished": len(got), "total": len(tasks), "stale": stale}
    for k, net in enumerate(NETWORKS):
        out[f"goals_{net}"] = [got.get(k * n + r) for r in range(n)]
    return out


def run(scale="book", seed=0, progress=True, *, jobs=1, scheduler=None, cache_dir=None) -> Result:
    """Run the experiment (see the module docstring); ``jobs``/``scheduler``/``cache_dir`` go to
    ``seqbook.parallel.sweep`` for the evolutionary runs (resumable with ``cache_dir``)."""
    from seqbook.parallel import sweep

    t_start = time.perf_counter()
    cfg = settings(scale)
    n = cfg["n_runs"]
    res = Result()
    m = res.metrics
    m.update(scale=scale, n_runs=n, generations=cfg["generations"],
             population=cfg["population"], n_states=cfg["n_states"], n_steps=cfg["n_steps"],
             maze=cfg["maze"])  # fmt: skip
    tasks = run_tasks(scale, seed)
    order = execution_order(n)
    t0 = time.perf_counter()
    done = sweep(evolve_run, [tasks[i] for i in order], n_jobs=jobs, scheduler=scheduler,
                 cache_dir=cache_dir, progress=progress, desc="paine2005 runs")  # fmt: skip
    m["evolution_seconds"] = time.perf_counter() - t0
    out = [None] * len(tasks)
    for j, i in enumerate(order):
        out[i] = done[j]
    runs = {net: out[k * n : (k + 1) * n] for k, net in enumerate(NETWORKS)}
    genomes = {net: NetworkGenome(net, n_states=cfg["n_states"]) for net in NETWORKS}
    for net in NETWORKS:
        goals = np.array([r["goals"] for r in runs[net]])
        m[f"goals_{net}"] = goals.tolist()
        m[f"mean_goals_{net}"] = float(goals.mean())
        m[f"goals_sem_{net}"] = sem(goals)
        m[f"runs_5plus_{net}"] = int((goals >= SUCCESS_GOALS).sum())
        res.arrays[f"best_goals_{net}"] = np.stack([r["best_goals"] for r in runs[net]])
        res.arrays[f"mean_goals_{net}"] = np.stack([r["mean_goals"] for r in runs[net]])
        res.arrays[f"best_fitness_{net}"] = np.stack([r["best_fitness"] for r in runs[net]])
        res.arrays[f"genomes_{net}"] = np.stack([r["best_genome"] for r in runs[net]])
    gb = genomes["bottleneck"]
    goals_b = np.array(m["goals_bottleneck"])
    ok = np.flatnonzero(goals_b >= SUCCESS_GOALS)
    use = ok if ok.size else np.arange(n)
    m["motor_tau_over_upper_tau"] = float(np.median(
        [tau_ratio(gb, runs["bottleneck"][r]["best_genome"]) for r in use]))  # fmt: skip
    m["motor_tau_over_upper_tau_runs"] = int(use.size)
    m["motor_tau_over_other_tau_standard"] = float(np.median(
        [tau_ratio(genomes["standard"], r["best_genome"], "rest") for r in runs["standard"]]))  # fmt: skip
    champ = int(np.argmax(goals_b))
    g = runs["bottleneck"][champ]["best_genome"]
    m["champion_run"], m["champion_goals"] = champ, int(goals_b[champ])
    maze = maze_of(cfg["maze"])
    steps = cfg["n_steps"]
    grid_c = np.linspace(0.02, 0.98, cfg["clamp_grid"])
    cmap = clamp_map(gb, g, grid_c, steps, maze)
    m["bn_clamp_fractions"] = {"left": float(np.mean(cmap == "L")),
                               "right": float(np.mean(cmap == "R")),
                               "collision": float(np.mean(cmap == "none"))}  # fmt: skip
    res.arrays["clamp_grid"], res.arrays["clamp_map"] = grid_c, cmap
    grid_t = np.linspace(0.05, 0.95, cfg["tn_grid"])
    gmap = tn_map(gb, g, grid_t, steps, maze)
    p1, p3, frac, c1, c3 = tn_purities(gmap)
    m["tn_map_first_turn_purity"], m["tn_map_third_turn_purity"] = p1, p3
    m["tn_map_first_turn_chance"], m["tn_map_third_turn_chance"] = c1, c3
    m["tn_map_goal_fraction"] = frac
    res.arrays["tn_grid"], res.arrays["tn_map"] = grid_t, gmap
    dec = decoupling(gb, g, steps, maze)
    m["decoupled_upper_correlation"] = dec["corr"]
    res.arrays["champion_poses"] = dec["intact"].poses
    res.arrays["champion_units"] = dec["intact"].units
    res.arrays["champion_goals"] = np.array([x or "" for x in dec["intact"].goals])
    res.arrays["cut_units"] = dec["cut"].units
    res.arrays["cut_poses"] = dec["cut"].poses
    res.arrays["champion_genome"] = g
    agree, sets, goals_rep = replay(genomes, runs, steps, maze)
    m["pymunk_replay_agreement"], m["pymunk_replay_same_goal_sets"] = agree, sets
    for net in NETWORKS:
        res.arrays[f"replay_twin_{net}"] = goals_rep[net]["twin"]
        res.arrays[f"replay_pymunk_{net}"] = goals_rep[net]["pymunk"]
    for net in NETWORKS:  # the routes with the task neurons held constant
        G = np.stack([r["best_genome"] for r in runs[net]])
        cc = constant_code_goals(genomes[net], G, steps, maze)
        m[f"constant_code_goals_{net}"] = cc.tolist()
        m[f"constant_code_runs_same_{net}"] = int(np.sum(cc == np.array(m[f"goals_{net}"])))
    m["seconds"] = time.perf_counter() - t_start
    _add_claims(res)
    return res


__all__ = ["run", "settings", "MAZES", "MAZE", "QUICK_MAZE", "maze_of", "evolve_run", "run_tasks", "execution_order", "finished_runs", "sem", "clamp_map", "tn_map", "tn_purities", "purity_gain", "decoupling",
           "tau_ratio", "replay", "constant_code_goals", "variant_fitness", "junction_arrivals", "ARRIVAL_BEFORE", "VARIANTS", "NOISY_SD", "NOISY_REPEATS", "METRICS", "CLAIMS", "DESCRIPTION", "TURN_STRINGS",
           "goals_fitness", "task_state_spread", "SPREAD_STEP"]  # fmt: skip
