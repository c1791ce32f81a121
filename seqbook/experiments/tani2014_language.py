"""Chapter 09: binding words and actions — two RNNPBs bound through their PB (Tani 2014, §III-B,
after Sugita & Tani 2005).

Two modules learn together:

* the **linguistic** RNNPB, ``RNNPB(10, 50, 4, 6)``, reads a two-word imperative sentence one
  word a step (9 words and a start symbol, :mod:`seqbook.tasks.language`) and predicts the next
  word; the start unit's output is weighted 0 in the loss (``Batch(weights=)``), so its 10
  outputs act as the paper's 9;
* the **behavioural** RNNPB, ``RNNPB(26, 70, 4, 6)``, predicts the robot's next 26-D perception
  (21 camera features, 2 torques, 2 wheel speeds, the arm angle) in the pymunk objects scene, from
  3 tutor demonstrations of each of the 18 sentences (:func:`seqbook.tasks.objects.demonstrations`),
  and, during training, rollouts in which the module acts and the tutor takes over and finishes
  (:func:`corrected_rollouts`; loss weight 0 on the module's own steps).

Each sentence has a PB vector in each module. For the 14 *bound* sentences both PBs are learned by
their own module's error and pulled toward each other (``Δρ_L += k_b (p_B − p_L)`` and back;
:func:`seqbook.nn.fit_bound`); the 4 *unbound* behaviours (set 0 of
``tasks.language.HELDOUT_SETS``, the paper's: ``push red|left``, ``point green|right``) are learned
by the behavioural module alone, and their sentences are never shown to the linguistic module.

Then, judged in the simulated world: each of the 18 sentences is *recognised* by PB regression in
the linguistic module (weights frozen), and that PB drives the behavioural module in closed loop:
it senses the world, its predicted wheel speeds are the wheel commands and its predicted arm angle
becomes the arm rate (:func:`seqbook.tasks.objects.command_from_prediction`). A sentence succeeds
when the world's events show the right act on the right object and no other act
(:func:`seqbook.tasks.objects.succeeded`). The recognised PBs of the 18 sentences, on their first
two principal components, are probed for verb and object (leave-one-out linear probes: the grid of
Fig. 7), and the distance between synonymous sentences is compared with the distance between
sentences with the same verb and different objects (``synonym_distance_ratio``). At ``paper``
scale the whole experiment is repeated for the 3 held-out sets, and once with 8 sentences removed
(``REMOVED_8``).

Measured with the tutor's drive ramp (:data:`TUTOR`, session 12, 2026-12-18; seed 0, ``book``,
``E.run`` through a sweep cache, 340 CPU s, 19.6 min wall at load ≈ 7): RMSE 0.0114
(linguistic) and 0.0166 (behavioural); recognised by the linguistic module, **11 / 14 bound and
2 / 4 unbound** sentences are carried out; probes 0.28 (verb) and 0.83 (object), synonym ratio
0.73 (re-measured in session 14, 2026-12-18, by the chapter's book run from scratch: the same
numbers to the last digit, and the same table of :func:`unbound_chain`; the whole chapter 375
CPU s, 18.2 min wall at load ≈ 6). Over four draws of the test scenes (``seed + 1000 … 1003``): from the learned PBs 12, 14,
13, 14 of 14 bound and 3, 3, 4, 3 of 4 unbound (all hits but one carried out in three draws);
from the recognised PBs 11, 13, 11, 12 bound and 2, 2, 2, 2 unbound. The same four draws on the
network trained without the ramp (this session, the same code otherwise): learned 10, 9, 8, 11
and 3, 4, 4, 4; recognised 9, 9, 8, 11 and 1, 1, 1, 1. The diagnosis that led to the ramp is in
:data:`TUTOR`'s comment; what still fails: the unbound points and the verb × noun grid of the
recognised PBs (the verb probe fell from 0.83 to 0.28 while the object probe rose from 0.50 to
0.83). The verb and the object are in the recognised PBs, though not on two components:
leave-one-out linear probes on the first 2 / 3 / 4 / all 6 principal components give verb 0.28 /
0.61 / 0.89 / 1.00 and object 0.83 / 0.94 / 1.00 / 1.00 (without the ramp 0.83 / 0.67 / 0.89 /
1.00 and 0.50 / 0.94 / 0.83 / 1.00); the components' variance shares are 0.30, 0.21, 0.19,
0.12, 0.11, 0.06, so no plane holds the grid the paper draws (its Fig. 7 is on 2). The
paragraphs below were measured before the ramp, except those marked session 13.

Measured before the drive ramp (seed 0, ``book``, 6000 epochs with three rounds of corrected rollouts, the word targets
0.1 / 0.9; 419 s of CPU — 412 s user, 7 s system — 777 s wall on a 2-core machine at load ≈ 3.5;
the training alone 405 CPU s): RMSE 0.0140 (linguistic; ≤ 2 × the paper's 0.0091) and 0.0179
(behavioural; paper 0.025); the bound PBs agree within 0.0008; every corrected rollout of the 3
rounds (54 each) ended in the right act. From its own learned PBs the behavioural module carries
out 13 / 18 sentences (points 6 / 6, pushes 5 / 6, hits 2 / 6; 9 / 18 before the corrected
rollouts, 4 / 18 before the camera and the arm servo). Recognition now returns to the learned PB
of each bound sentence within 0.0056 per unit (mean; at most 0.014; it was 0.09 with 0/1 word
targets). Recognised by the linguistic module (500 Adam steps then), 6 / 14 bound and 1 / 4
unbound sentences are carried out; probes 0.83 (verb) and 0.44 (object), synonym ratio 0.77.
With the search run to convergence (:data:`REC_ITERATIONS` = 4000; re-measured 2026-12-18 on a
fresh machine, the same training: 309 CPU s, 742 s wall at load ≈ 5): **9 / 14 bound and 1 / 4
unbound**, probes 0.83 and 0.50, synonym ratio 0.76. The claims on success,
the grid and the synonyms do not hold at this budget. What still fails, measured: (1) the closed
loop is fragile in the PB — 4 bound sentences done from the learned PB fail from a recognised PB
at most 0.014 per unit away (point centre never raises the arm; push green; hit left and hit red
end 0.13-0.15 m from the object with the arm just rising); (2) the hits run out of time: in the
trials from the recognised PBs all 6 hits end at step 150 still approaching (0.10-0.45 m from the
object; the stopping distance is 0.12 m) or with the arm part-way up, while the tutor's hits end
at step 102-139 (measured once with 200 steps, ``N_STEPS``: no
better, 10 / 18 from the learned PBs, 5 / 14 + 1 / 4). Why they run out of time, measured on
the book network from its learned PBs (one draw, ``seed + 1000``; 13 / 18, four of the five
failures hits): the approach, not the swing — every hit that reaches its object swings at 2.1-6
rad/s (``hit_rate`` 2), but "hit centre" drives at 0.02 m/s where its tutor drives at 0.13 (and
"push centre", to the same object, at 0.14), and "hit blue" drives at the tutor's 0.10 m/s for
50 steps, stops short and crawls at 0.02; with 250 steps 14 / 18 (two more hits, one hit then
also points); (3) for the 4 unbound sentences the PB the
linguistic module finds lies 0.20-0.26 per unit from the behaviour module's learned PB: no
verb × noun grid forms (noun probe 0.44), so the unbound sentences are not understood (1 / 4, push
left). Intermediate measurements with the same code: two rounds of corrected rollouts (after
3000 and 5000 epochs; 441 CPU s): 12 / 18 from the learned PBs, 6 / 14 + 1 / 4, probes 0.83 and
0.44; one and two rounds added to a finished run (1000 epochs each at lr 0.001): 9 → 12 → 14 / 18
from the learned PBs, but with 0/1 word targets 1 / 14 + 0 / 4 recognised. Before the corrected
rollouts and with 0/1 targets (this code's predecessor, 278 CPU s): 9 / 18 from the learned PBs,
5 / 14 + 1 / 4, probes 1.0 and 0.28, synonym ratio 0.80 — recognition stopped 0.09 per unit from
the learned PBs, and other regression schedules measured then came no closer: Adam at lr 0.01
(0.15 per unit), plain gradient descent at lr 1 or 10 (0.27, 0.20), Adam from the mean learned ρ
(0.087). Measured once then with ``DEMO_START = dict(heading_sigma=np.deg2rad(8.0))`` (wider
start headings): 11 / 18 from the learned PBs, 1 / 14 + 0 / 4 — the default stays the tutor's
3°; and with ``MOTOR_MIX = 0.5`` (the motor dims half fed back in training; box camera, no dead
band): 1 / 14 + 1 / 4, 7 / 18 from the learned PBs — off. Measured once with the present code and
``PB_NOISE = 0.3`` (noise on the behavioural module's ρ in training, against the fragility in
the PB): 10 / 18 from the learned PBs, 6 / 14 + 0 / 4 recognised — off.

How much one world draw decides (measured 2026-12-18 on the book network, retrained on a fresh
machine with the same result as above — 6 / 14 + 1 / 4 recognised, 13 / 18 from the learned PBs;
:func:`act` runs one trial per sentence): over four draws of the test scenes (``seed + 1000 … 1003``) the learned PBs carry
out 13, 13, 12 and 15 of 18 sentences and the PBs recognised with 500 steps 7, 9, 9 and 10 (with
4000 steps, :data:`REC_ITERATIONS`: 10, 10, 9 and 12); the learned PBs with
Gaussian noise of 0.005 per unit added still 12 and 13, with 0.02 still 11 and 11; with 200 or 300
steps instead of 150, 15 and 14. So a count differs by about ±2 between draws, and the gap
between the learned and the recognised PBs is not the loop's fragility to any small change of
the PB: it was systematic, in the sentences whose recognised PB (500 steps) moved in a
particular direction (point centre failed in all four draws from that PB and in none from its
learned one), and in the unbound ones.

Where the grid fails (our diagnostic, same network, 2026-12-18): for each sentence the PB a verb ×
noun grid would predict from the others, ``pb(v n') + pb(v' n) − pb(v' n')`` averaged over the 10
other-verb / other-noun pairs, against the PB the module has. Bound sentences: the behavioural
module's learned PBs lie 0.113 per unit (0.048-0.190) from that prediction, the linguistic
module's recognised PBs 0.063 (0.031-0.100). Unbound: the recognised PBs 0.067-0.169 (push left,
push red, point right, point green: 0.067, 0.090, 0.108, 0.169), the behavioural module's own
learned PBs of those behaviours 0.17-0.37 (0.174, 0.166, 0.279, 0.366), against a spread of the
PBs of 0.33 per unit about their mean. The linguistic module places an unbound sentence about
where its words put it; the behaviour the module learned alone sits off the grid, so the grid
point does not drive it.

Why the grid point is out of reach (our diagnostic, same network, 2026-12-18). The learned PBs
sit near the faces of the unit cube (61 % of the values below 0.15 or above 0.85), so the grid
prediction ``pb(v n') + pb(v' n) − pb(v' n')`` of an unbound sentence from the bound PBs alone
falls *outside* the cube (components 1.53, 1.16, 1.13): no PB can reach it, and the linguistic
module's recognised PB is the nearest point it can fit, 0.085-0.146 per unit away. It is not a
local minimum of the search: started from 0.5 and from each of the 14 learned PBs, PB regression
ends at the same point for every unbound sentence (word errors equal to 1e-5). Where it is in
reach, the behavioural module does generalise: driven from that bound-only grid prediction
(clipped into the cube), it carries out both unbound pushes in three of three scene draws, but
neither point. Three trainings measured against the saturation (``book``, seed 0; not adopted):
the PB's Adam step scaled by 0.1 (PBs still saturated, spread 0.27; 8-11 / 14 bound and 0-1 / 4
unbound recognised over three draws); the PBs of both modules by the paper's plain gradient
with momentum (ε = 30, m = 0.9; spread 0.28, 8-10 / 14 and 0 / 4); a weight decay on ρ
(:data:`PB_DECAY`: the grid moves inside the cube and the unbound sentences rise to 3 / 4, but
the bound ones become fragile).

Why the verb is not on the first two components (our diagnostic, :func:`factor_shares`; the
network of the drive ramp, book seed 0, session 13, 2026-12-18). Of the recognised PBs'
variance the object explains 44 %, the verb 30 %, the word within a synonym pair (colour or
place) 23 %, the rest 2.5 %. PC 1 and PC 2 (30 and 21 %) are 75 and 65 % object; the verb
sits on PC 3 and PC 4 (66 and 65 % of theirs), the synonym word on PC 5 and PC 6 (65 and 64 %).
The behavioural module's learned PBs (18) are the same picture: object 48 %, verb 27 %, word
16 %, rest 9.5 %; PC 1-2 92 and 85 % object, the verb on PC 3 and PC 5. For the 14 bound
sentences the two modules' learned PBs are one set (the binding: shares equal to 0.001). Why
two components cannot hold the grid: each factor's three level means form a near-equilateral
triangle (second / first singular value 0.76 for the verb, 0.81 for the object; 0 would be a
line), so each factor takes a plane of its own and verb × object needs four dimensions; the
paper's Fig. 7 grid has each factor's levels in a row. The object comes first because it is
the larger factor in both modules, though not because the behaviours differ most by object:
the demonstrations (loss-weighted perception, 54 × 151 × 26) differ by verb 38 % and by object
41 % (their interaction 19 %, the synonym word 0.2 %, demonstrations of one sentence 2.5 %).
What the words bring: the linguistic module trained alone (``k_b = 0``, the same schedule,
RMSE 0.0166) puts the synonym word first — 44 % of its learned PBs' variance (PC 1 96 % word),
verb 34 %, object 21 %; recognised, its synonym ratio is 1.03. Binding moves the object into
the linguistic PBs (21 → 39 %) and the word out of first place (44 → 26 %), but not away: the
behavioural module's PBs keep 16 % of their variance for a word distinction its behaviours do
not have (0.2 % of the demonstrations) — that is the synonym ratio of 0.73.

The binding strength (``K_B``; book, seed 0, one training each, session 13, 2026-12-18; the
numbers in :data:`K_B`'s comment). Even 0.1 binds every pair within 0.005 per unit (2.0:
0.0002), so across 0.1-2.0 the two modules share their PBs; what the strength changes is who
gives way. The linguistic module's own error rises twelve-fold with it (RMSE 0.0010, 0.0114,
0.0137 at 0.1, 0.5, 2.0), the object probe rises (0.78, 0.83, 0.94) and the verb probe falls
(0.39, 0.28, 0.11): the stronger the pull, the more the shared PBs take the behaviour's shape,
in which the object is the larger factor. The behaviours carried out move little: from the
learned PBs 11.75, 13.25, 13.0 of 14 bound (four draws; ± 2 a draw), recognised 13.75, 13.75,
14.0 of 18 in all. The strength is not what keeps the unbound sentences off their grid points
(their recognised PBs lie 0.04-0.19, 0.05-0.30 and 0.04-0.30 from their grid
predictions, RMS per unit).

The saturation without the behaviour module's decay (session 13; :data:`PB_DECAY`'s comment):
with the decay on the linguistic module's ρ only (4e-6), the PBs leave the cube's faces (4 % of
the values within 0.15 of a face, without 59 %) and the recognised PBs of the unbound sentences
land on their grid points (0.008-0.044 RMS per unit), yet only 1, 1, 0, 2 of the 4 are carried
out over four scene draws: the behaviours the module learned without their sentences lie
0.12-0.28 from those points, and the grid point does not call them up. With the saturation
removed, the failure is the behavioural module's alone: binding 14 behaviours does not make it
interpolate the 4 it learned alone. With 1e-6 on both modules the grid forms inside the cube in
every measure (no PB value near a face; the bound behavioural PBs 0.038 from their grid
predictions, without 0.138), yet the unbound sentences are carried out 1 of 4 in each of four
draws and the bound ones lose (11.0 of 14 from the learned PBs, without 13.25): the PBs shrink
to a spread of 0.12 per unit (0.36 without), and (our reading) behaviours closer together in
the PB are told apart less well in closed loop. Over the five networks measured this session
(k_b 0.1, 0.5 — session 12's network — and 2.0, and the two decays) the four-draw mean of the
unbound sentences carried out after recognition was 1.0-2.0 of 4, whatever the grid distance.
Which ones (the same four draws, recognised PBs): without a decay (k_b 0.1, 0.5, 2.0) the two
unbound pushes are carried out in 3-4 of 4 draws each and the two unbound points in none; with
the decay on the linguistic module 2 and 2 of 4 pushes and still no point; with 1e-6 on both the
other way round: "point green" 3 / 4, "point right" 1 / 4, both pushes 0 / 4. From their own
learned PBs the module carries out both unbound points 3-4 / 4 in every network, and "push left"
0-2 / 4. Our reading: without the decay the grid point of a point lies too far from the point behaviours,
and the decay that brings it near costs the pushes.

Where the chain words → PB → behaviour breaks, per unbound sentence (our diagnostic,
:func:`unbound_chain`; session 12's network, book seed 0; session 14, 2026-12-18; four scene
draws, ``seed + 1000 … 1003``, 22 CPU s). Three PBs per unbound sentence: (a) the behavioural
module's own learned PB, (b) its grid point from the 14 bound behavioural PBs (clipped into the
cube; unclipped, the points' grid points reach 1.07 and 1.62), (c) the PB the linguistic module
recognises. Distances in units of the bound behavioural PBs' mean nearest-neighbour spacing
(0.784, Euclidean); successes of 4 draws at 5 points along each segment (t = 0, ¼, ½, ¾, 1)::

    sentence      a-b   a-c   b-c   a -> c      b -> c      a -> b
    point right   0.87  0.79  0.21  4 1 0 0 0   0 0 0 0 0   4 4 0 0 0
    point green   1.25  1.28  0.47  4 1 0 0 0   0 0 0 0 0   3 0 0 0 0
    push left     0.54  0.54  0.13  3 4 4 3 4   4 4 3 4 4   3 4 4 3 3
    push red      0.47  0.56  0.14  4 4 4 4 4   4 4 4 4 4   3 4 4 4 4

The words do their part: each recognised PB lies near its grid point (0.13-0.47 spacings).
For the pushes the whole region pushes the right object: (a), (b), (c) and the segments between
them. For the points it breaks in the behavioural module: from its own learned PB it points at
green in 4 / 4 draws (both synonyms, whose learned PBs coincide: 0.07 spacings apart), a quarter
of the way toward (c) in 1 / 4, and from there on, and everywhere on (b) → (c), it does nothing
(no act; once it pointed at blue). The pocket of PB space that calls up "point at the right
object" is small (under a quarter of 0.8-1.3 spacings) and lies 0.9-1.25 spacings from where the
bound behaviours put its grid point, and the grid point calls up no act the world counts: for
pointing at the right object the behavioural PB space has no grid. What the robot does there
(two draws, traced): from the grid point and from the recognised PB of "point right" it turns to green (heading error −4° and −5° at the
end, from −30° to −40°) and stays, but its arm stops 0.3-0.7 rad short of straight ahead
(from its learned PB 0.0 rad), so its ray misses the object — half of the behaviour; for
"point green" it turns past the object (+30° from the grid point, +51-55° from the recognised
PB) and the arm stays back (2.2-3.1 rad). (The grid points of two synonyms, from
different bound rectangles, are themselves 0.99 and 0.88 spacings apart, as far as
neighbouring sentences: even the bound behavioural PBs are only a rough grid.)

Two trainings against that break (session 14, 2026-12-18, book seed 0, one training each; the
rule, set before the runs in ``/work/lead14/h18/RULE.md``, counts no claim: a setting is adopted
only if the bound sentences carried out from the learned PBs over four scene draws do not lose
beyond 1 of 14, both RMSEs stay within 10 % and the mean distance (a)-(b) falls by 20 %)::

    setting                        RMSE L / B        learned bound  (a)-(b), 4 unbound      mean
    unbound from the start (kept)  0.0114 / 0.0166   12 14 13 14    0.87 1.25 0.54 0.47    0.78
    UNBOUND_FROM = 1               0.0014 / 0.0173   11 14 14 14    0.76 1.07 0.79 1.13    0.94
    PB_DECAY = (0, 1e-6)           0.0142 / 0.0172   11 12 10 12    1.18 1.50 0.57 0.59    0.96

Neither is adopted. Learned late (:data:`UNBOUND_FROM`), the unbound behaviours settle no nearer
their grid points in a PB space the bound pairs have already shaped, and the grid points of the
points still call up nothing (0 of 4 along (b) → (c)); recognised, 9, 13, 14, 13 bound and 0 of
4 unbound are carried out. With the decay on the behavioural module's ρ only (the untested cell
of session 13's two decays) nothing saturates, the PBs shrink to a spacing of 0.228 (spread 0.12
per unit) and the points' pocket widens instead of moving: along (a) → (c) "point right"
succeeds 4 4 3 4 1 of 4, along (b) → (c) 2 2 2 2 1 ("point green" 4 0 3 4 3 and 1 0 2 3 2) — the
grid point now calls up the point about half the time — while "push left" fails from its own
learned PB's neighbourhood (2 0 0 0 0); recognised 11, 11, 11, 11 bound and 1, 3, 2, 2 unbound
(kept: 11, 13, 11, 12 and 2, 2, 2, 2), seed-0 probes 0.22 / 0.78, synonym ratio 0.69. So the
distance (a)-(b) and the success at the grid point need not move together: a smoother PB space
can reach a far pocket.

Why the weights and not a wider ``RNNPB``: the linguistic module needs 10 inputs and 9 outputs.
Weighting the start unit's output 0 gives exactly the paper's loss with the existing engine (whose
bit-identical and gradient tests stay as they are); the start unit's predicted value is never read.

Our choices (the paper leaves them open): the camera of ``SCENE`` — the paper's 7 sectors × 3
colours, each sector a triangular receptive field overlapping its neighbours (15 rays a sector)
instead of a box: with box sectors an object anywhere within ±5° of the heading gives the same
21 features (and +3° the same as −3°) while the arm's ray meets an object at 0.6 m only within
±3.8°, so the perception could not tell the module whether it points at the object (measured:
tests/test_mobile_objects.py); the arm's servo in the adapter with a soft dead band
(``ARM_DEADBAND``: the module's own arm-angle RMSE on the demonstrations, measured after each
training) — with the one-step gain 1 / dt alone the wobble of the predicted angle (a few
hundredths of a radian) moved the arm faster than the 0.3 rad/s of a *held* point; Adam instead
of gradient descent; the binding strength ``K_B``; word targets 0.1 / 0.9 (``WORD_LEVELS``: with
0/1 targets the word error has no finite minimum and PB regression drifts past the learned PB);
the corrected rollouts (``CORRECTIONS``, the scale's ``corrections_after``: DAgger-style data in
which the tutor takes over from the states the module reaches); 150 steps (7.5 s) per
demonstration and trial (``N_STEPS``); the gentler tutor of
``TUTOR`` (turn gain 2 /s, at most 1 rad/s) so that a demonstration's turn spans several steps,
with a drive ramp (a push or hit drives while it turns, faster as it faces its object) so that
when the robot sets off is something its camera shows; the
torque dims weighted ``TORQUE_WEIGHT`` in the behavioural loss (they are spiky at contacts) and the
motor dims ``MOTOR_WEIGHT`` (they move the robot); input noise ``INPUT_NOISE`` on the behavioural
module's inputs in training (the targets stay clean: a regulariser for acting in closed loop); the
arm-rate gain 1 / dt of the adapter; test worlds from new random starts (``seed + 1000``); PB
regression by Adam from PB 0.5.
"""

from __future__ import annotations

import numpy as np

from seqbook import analysis, config, nn
from seqbook import loop as L
from seqbook.experiments import Result
from seqbook.robots.mobile_objects import ObjectsScene, ObjectsWorld, observation_bounds
from seqbook.tasks import language as lang
from seqbook.tasks import objects as O

DESCRIPTION = (
    "Chapter 09: linguistic and behavioural RNNPBs bound through PB — 18 sentences, 4 never "
    "bound, recognised and carried out in the pymunk objects scene (Tani 2014, §III-B)"
)
METRICS = (
    "lang_rmse",
    "behav_rmse",
    "success_bound",
    "success_unbound",
    "pb_verb_probe_accuracy",
    "pb_noun_probe_accuracy",
    "synonym_distance_ratio",
    "heldout_sets",
    "success_unbound_when_8_removed",
)
CLAIMS = (
    "lang_rmse_small",
    "behav_rmse_small",
    "bound_sentences_carried_out",
    "unbound_sentences_carried_out",
    "pb_grid",
    "synonyms_together",
    "heldout_sets_generalise",
    "removing_8_loses_generalisation",
)

N_WORDS = lang.N_UNITS  # 9 words + the start symbol
#: Adam iterations of PB regression in the linguistic module at ``book`` and ``paper`` (our
#: choice, by the search's own objective: the word error no longer falls). Measured on the book
#: network (seed 0, 2026-12-18): mean word error 0.0011677 / 0.0011533 / 0.0011481 / 0.0011463 /
#: 0.0011459 after 500 / 1000 / 2000 / 4000 / 8000 iterations (the last doubling: −0.04 %), the
#: bound sentences' recognised PBs 0.0056 / 0.0024 / 0.0015 / 0.0011 / 0.0012 per unit from the
#: learned ones; 4000 iterations take 0.7 CPU s for the 18 sentences. The 500 used before
#: stopped the search early: with it 6, 8, 8 and 9 of the 14 bound sentences were carried out
#: over four draws of the test scenes, with 4000 iterations 9, 9, 8 and 11
REC_ITERATIONS = 4000
LANG_SIZES = dict(n_hidden=50, n_context=4, n_pb=6)  # Tani 2014, §III-B
BEHAV_SIZES = dict(n_x=26, n_hidden=70, n_context=4, n_pb=6)
LANG_RMSE_PAPER, BEHAV_RMSE_PAPER = 0.0091, 0.025
#: binding strength k_b (our choice). Measured at ``book``, seed 0 (session 13, 2026-12-18; one
#: training each; the rule, set before the runs: a value replaces 0.5 only if both RMSEs stay
#: within 10 % of 0.5's and the bound sentences carried out from the *learned* PBs, mean of four
#: scene draws, rise by more than 1 — or tie and the bound PBs' grid distance falls by 20 %):
#: k_b 0.1 / 0.5 / 2.0 — RMSE linguistic 0.0010 / 0.0114 / 0.0137, behavioural 0.0167 / 0.0166 /
#: 0.0166; learned PBs 11.75 / 13.25 / 13.0 of 14 bound (draws 12 10 12 13 / 12 14 13 14 /
#: 12 14 13 13) and 3.5 / 3.25 / 3.25 of 4 unbound; recognised 12.0 / 11.75 / 12.0 bound and
#: 1.75 / 2.0 / 2.0 unbound; seed-0 probes (verb, object) 0.39, 0.78 / 0.28, 0.83 / 0.11, 0.94;
#: synonym ratio 0.63 / 0.73 / 0.74; bound PBs' grid distance (behavioural, RMS per unit) 0.111 /
#: 0.138 / 0.144; largest bound gap |p_L - p_B| 0.0048 / 0.0019 / 0.0002. 0.1 loses bound
#: sentences, 2.0 the linguistic RMSE (0.0137 > 1.1 × 0.0114), so 0.5 stays
K_B = 0.5
#: target values (off, on) of the linguistic module's word outputs (our choice): inside (0, 1),
#: so the sigmoid outputs can meet them and the word error has a finite minimum at the learned
#: PB. With 0/1 targets the error falls on as the outputs saturate, and PB regression drifts
#: past the learned PB along the directions that sharpen the words (measured with the PBs of a
#: book run held fixed: recognition 0.069 per unit from the learned PB with 0/1, 0.008 with
#: 0.1/0.9)
WORD_LEVELS = (0.1, 0.9)
#: the tutor whose demonstrations are learned (our choice: turns spread over several steps, and
#: a push or hit already drives while it turns, its speed rising from 0 at a heading error of 15°
#: to full at 1°, ``drive_ramp``). Without the ramp the tutor turned on the spot and set off at
#: full speed the moment the heading error fell below 1°, a step no camera feature can see: the
#: demonstrations set off 2-10 steps after the start at random, the module learned the average
#: (predicted wheel speed 0.55 in unit scale where the tutor drives at 0.88), and in closed loop
#: it never set off and crawled at 0.02 m/s (measured 2026-12-18 on the book network: "hit
#: centre"; from its learned PBs 2 of 6 hits carried out). With the ramp (15°, set before the
#: run, not tuned), book seed 0, over four scene draws: from the learned PBs 16.5 of 18 on
#: average (hits 5-6 of 6; without 13.25, hits 2-4), recognised 13.75 (without 10.25)
TUTOR = O.TutorParams(turn_gain=2.0, max_turn=1.0, push_speed=0.15, drive_ramp=np.deg2rad(15.0))
#: loss weight of the two torque dims in the behavioural module (our choice)
TORQUE_WEIGHT = 0.2
#: loss weight of the three motor dims (wheel speeds, arm angle), which drive the robot (our choice)
MOTOR_WEIGHT = 3.0
#: input noise of the behavioural module in training (our choice; scaled units)
INPUT_NOISE = 0.02
#: share of its own prediction the behavioural module reads on the motor dims (wheel speeds, arm
#: angle) in training: in the world these are echoes of its own commands (our choice: off; see
#: the module docstring for the one measurement with 0.5)
MOTOR_MIX = 0.0
#: noise on the behavioural module's internal PB values ρ in training (``fit_bound``'s
#: ``pb_noise``; our choice: off): the module learns each behaviour from a neighbourhood of its PB
#: rather than from one point. Measured once at ``book`` with 0.3 (against the fragility of
#: the closed loop in the PB; 450 CPU s): 10 / 18 from the learned PBs, 6 / 14 + 0 / 4
#: recognised — no better, so off
PB_NOISE = 0.0
#: weight decay of both modules' PB logits ρ in training (``fit_bound``'s ``pb_decay``; the
#: paper has none; our choice: off). A pull of every PB toward 0.5 that keeps the PBs off the
#: faces of the unit cube, so that a verb × noun grid can lie inside it (the module docstring,
#: "Where the grid fails"). Measured once at ``book`` with 4e-6 (285 CPU s): the recognised PBs
#: of the unbound sentences land within 0.011 per unit of the grid point (0.085-0.146 without),
#: 9 / 14 bound and **3 / 4 unbound** carried out (without: 9 / 14 and 1 / 4), probes 0.11 (verb)
#: and 0.78 (noun) (without: 0.83, 0.50), synonym ratio 0.73; over three scene draws 9 / 8 / 5
#: bound and 3 / 2 / 2 unbound, i.e. the same total on average, traded from the bound sentences
#: to the unbound ones. With 2e-5 the PBs shrink ten-fold and the bound ones fail (2-8 / 14);
#: with 1.5e-6 (spread 0.08) 8-9 / 14 bound and 0 / 4 unbound over the same three draws.
#: A soft wall instead of the pull (measured 2026-12-18, 312 CPU s of training, a probe not in the
#: library: ``0.01 * sign(ρ) * max(|ρ| - logit(0.9), 0)`` added to ρ's gradient, so the PBs may
#: spread inside [0.1, 0.9] without being drawn toward 0.5): the spread stays 0.31, the grid
#: points of the unbound sentences still leave the cube (up to 1.49), and over three scene draws
#: the learned PBs carry out 9 / 9 / 7 bound and 3 / 4 / 4 unbound, the recognised ones 8 / 10 / 7
#: and 2 / 1 / 1 — no better than without. Measured again with the tutor's drive ramp (session
#: 12, 4e-6, 386 CPU s; adopted only if the bound sentences did not lose, a rule set before the
#: run): seed 0 10 / 14 bound and 3 / 4 unbound recognised, probes 0.67 / 0.61, RMSE 0.0172 /
#: 0.0183; over four scene draws the learned PBs 8, 8, 8, 9 of 14 bound (without the decay 12-14;
#: hits 2-3 of 6), the recognised ones 10, 7, 9, 10 bound and 3, 1, 2, 2 unbound (mean 11.0 of 18,
#: without 13.75). The bound ones lose again. Off until a setting keeps the bound ones.
#: Measured in session 13 (2026-12-18, book seed 0, the rule of :data:`K_B`'s comment, set before
#: the run) with the decay on the linguistic module's ρ only, ``(4e-6, 0.0)`` (346 CPU s; the
#: behavioural PBs follow through the binding, its 4 unbound ones are not decayed): the
#: saturation is gone (4 % of the PB values below 0.15 or above 0.85; without 59 %) and the
#: recognised unbound PBs land on their grid points (0.008-0.044 RMS per unit; without
#: 0.05-0.30), but the behavioural module's own unbound PBs stay 0.12-0.28 off them and from the
#: grid points it carries out 1, 1, 0, 2 of the 4 unbound over four scene draws (without 2, 2, 2,
#: 2); bound from the learned PBs 11, 12, 14, 14 (without 12, 14, 13, 14), recognised 11, 12, 13,
#: 13; RMSE 0.0138 / 0.0167 (the linguistic one 21 % above 0.0114), seed-0 probes 0.33 / 0.94,
#: synonym ratio 0.61. Not adopted (the linguistic RMSE); what it shows: once the words land on
#: the grid, the behaviour module does not act the grid point out. And with 1e-6 on both (session
#: 13, 345 CPU s, the same rule): no PB value within 0.15 of a face, spread 0.12 per unit
#: (without 0.36), every grid distance small (bound behavioural PBs 0.038, without 0.138; the
#: recognised unbound 0.010-0.036, the learned unbound 0.05-0.13), but from the learned PBs
#: 12, 9, 10, 13 of 14 bound (mean 11.0, without 13.25), recognised 10, 9, 11, 11 bound and 1, 1,
#: 1, 1 unbound; RMSE 0.0142 / 0.0172; probes 0.33 / 0.78, synonym ratio 0.68. Not adopted (the
#: bound sentences lose, and the linguistic RMSE). And with 1e-6 on the behavioural module only,
#: ``(0.0, 1e-6)`` (session 14, 324 CPU s of training; the rule of :data:`UNBOUND_FROM`'s comment,
#: set before the run): no PB value near a face, spread 0.12; learned bound 11, 12, 10, 12 (mean
#: 11.25), learned unbound 3, 4, 4, 3, recognised 11, 11, 11, 11 bound and 1, 3, 2, 2 unbound;
#: RMSE 0.0142 / 0.0172; the unbound learned PBs 1.18, 1.50, 0.57, 0.59 spacings from their grid
#: points (mean 0.96; without 0.78). Not adopted (bound, linguistic RMSE, distance)
PB_DECAY = 0.0


#: the stage of the schedule from which the unbound behaviours are learned (a binding schedule
#: the paper leaves open; our choice: 0, from the start). With ``s`` > 0 their demonstrations and
#: corrected rollouts are left out of the behavioural module's data in stages ``0 … s − 1``: their
#: PBs stay at the centre 0.5 (the zero gradient moves no Adam step) and they shape no weight
#: until the 14 bound pairs have shaped the PB space; then they join from the centre. Measured
#: once with 1 (session 14, 2026-12-18, book seed 0, 293 CPU s of training; the rule, set before
#: the run in /work/lead14/h18/RULE.md: adopted only if the bound sentences from the learned PBs
#: do not lose beyond 1 of 14 over four scene draws, both RMSEs stay within 10 % and the mean
#: distance of the unbound behaviours' learned PBs from their grid points, :func:`unbound_chain`'s
#: ``d_ab``, falls by 20 %): learned bound 11, 14, 14, 14 (13.25, as from the start), RMSE 0.0014
#: / 0.0173, but ``d_ab`` 0.76, 1.07, 0.79, 1.13 (mean 0.94; from the start 0.78) — the unbound
#: behaviours, joining a map the bound ones had shaped, settle no nearer their grid points. Not
#: adopted. Unbound carried out from their learned PBs 2, 1, 2, 2 of 4 (from the start 3, 3, 4,
#: 3), after recognition 0, 0, 0, 0; the recognised bound 9, 13, 14, 13; seed-0 probes 0.83 /
#: 0.33, synonym ratio 0.86. Learning the behaviours late lets the words shape the shared PBs:
#: the linguistic RMSE falls eight-fold (0.0114 → 0.0014) and the verb takes PC 1-2
UNBOUND_FROM = 0


def motor_mix(beta: float = MOTOR_MIX) -> np.ndarray:
    """Per-input mix (26,) of the behavioural module's training: ``beta`` on dims 23-25."""
    m = np.zeros(BEHAV_SIZES["n_x"])
    m[23:26] = beta
    return m


#: the scene the robot acts in (our choice: overlapping "triangle" receptive fields of the
#: camera's 7 sectors, 15 rays each, so the 21 visual features tell the heading error to an
#: object and its sign; see ``ObjectsScene.camera_tuning``)
SCENE = ObjectsScene(camera_tuning="triangle", rays_per_sector=15)
#: start variation of the training demonstrations, passed to ``tasks.objects.varied_start``
#: (the default 3° of heading, 1 cm of position and of each object)
DEMO_START = dict(heading_sigma=np.deg2rad(3.0))

#: the arm's servo in the adapter (``tasks.objects.command_from_prediction``): gain 1 / dt (reach
#: the predicted angle in one step) and a soft dead band of the size of the behavioural module's
#: own arm-angle prediction error — its RMSE on the demonstrations, measured after training
#: (``arm_prediction_rmse``; our choice: wobbles of the prediction smaller than its error do not
#: move the arm, so an arm held at an object stays still, while a swing is followed at full speed)
ARM_DEADBAND = "measured"

#: DAgger-style corrected rollouts (our choice, after Ross, Gordon & Bagnell 2011, with our tutor
#: as the expert): after each training stage named in the scale's ``corrections_after``, every
#: sentence is acted out ``n`` times by the behavioural module from its own learned PB in fresh
#: scenes; at a step drawn uniformly from ``[first, last]`` the tutor takes over
#: (``tasks.objects.ObjectsTutor.take_over``) and finishes the behaviour from the state the module
#: reached. These rollouts join the behavioural module's data with loss weight 0 on the module's
#: own steps, so it learns what to do next from the states it actually gets into — the
#: demonstrations alone never show a recovery from an error.
CORRECTIONS = dict(n=3, first=5, last=75)

#: steps (0.05 s) of each demonstration and of each trial in the world (our choice; the paper:
#: "more than 100"). Measured once with 200 (10 s, so that a slower module has time to finish a
#: hit; the tutor's pushes and hits end at step 97-139): 10 / 18 from the learned PBs, 5 / 14 +
#: 1 / 4 recognised, 529 CPU s — not better than 150, so 150 stays
N_STEPS = 150
PROBE_MIN = 0.9
SYNONYM_RATIO_MAX = 0.5


# ---------------------------------------------------------------------------------------------
# data
# ---------------------------------------------------------------------------------------------
def sentence_tasks(sentences=lang.SENTENCES) -> list[tuple[str, str]]:
    """``(behaviour, target)`` of each sentence: ``"push red"`` → ``("push", "red")``."""
    return [lang.parse(s) for s in lang.check_sentences(sentences)]


def language_batch(sentences) -> nn.Batch:
    """Next-word batch of the linguistic module (row i has PB row i; start output weighted 0;
    word targets :data:`WORD_LEVELS`)."""
    x, target, w = lang.next_word(sentences, WORD_LEVELS)
    return nn.Batch(x, target, weights=w)


def behaviour_weights(
    T: int, B: int, torque_weight: float = TORQUE_WEIGHT, motor_weight: float = MOTOR_WEIGHT
) -> np.ndarray:
    """Loss weights (B, T, 26) of the behavioural module: 1 for vision, ``torque_weight`` for
    the two torques, ``motor_weight`` for the wheel speeds and the arm angle."""
    w = np.ones(BEHAV_SIZES["n_x"])
    w[21:23] = torque_weight
    w[23:26] = motor_weight
    return np.broadcast_to(w, (B, T, w.size)).copy()


def behaviour_batch(demos: O.Demonstrations, torque_weight: float = TORQUE_WEIGHT) -> nn.Batch:
    """Next-step batch of the behavioural module; row b uses the PB of its sentence (``task``)."""
    x = demos.perception
    w = behaviour_weights(x.shape[1] - 1, x.shape[0], torque_weight)
    return nn.Batch(x[:, :-1], x[:, 1:], index=demos.task, weights=w)


def demonstrations(n_demo: int, seed: int, n_steps: int = N_STEPS) -> O.Demonstrations:
    """``n_demo`` tutor demonstrations of each of the 18 sentences (row task k = sentence k)."""
    return O.demonstrations(
        sentence_tasks(), n_demo, config.rng(seed), n_steps=n_steps, params=TUTOR, scene=SCENE,
        **DEMO_START,
    )  # fmt: skip


# ---------------------------------------------------------------------------------------------
# the two modules, trained together
# ---------------------------------------------------------------------------------------------
def modules(n_bound: int, seed: int = 0) -> tuple[nn.RNNPB, nn.RNNPB]:
    """The untrained linguistic (``n_bound`` PB rows) and behavioural (18 rows) RNNPBs."""
    g = config.rng(seed)
    ling = nn.RNNPB(N_WORDS, n_seq=n_bound, rng=g, **LANG_SIZES)
    beh = nn.RNNPB(n_seq=len(lang.SENTENCES), rng=g, **BEHAV_SIZES)
    return ling, beh


def train(
    demos,
    unbound,
    schedule,
    *,
    seed: int = 0,
    k_b: float = K_B,
    input_noise: float = INPUT_NOISE,
    corrections_after=(),
    n_corrected: int = CORRECTIONS["n"],
    unbound_from: int | None = None,
    progress=False,
):
    """Train both modules with the sentences of ``unbound`` left unbound.

    Parameters
    ----------
    demos : Demonstrations
        Of the 18 sentences (``demonstrations``).
    unbound : sequence of str
        Sentences the linguistic module never sees (their behaviours are learned unbound).
    schedule : list of (epochs, lr)
        Adam stages (both modules).
    k_b : float
        Binding strength.
    input_noise : float
        Input noise of the behavioural module (the linguistic one reads clean words).
    corrections_after : sequence of int
        After each of these stages (indices into ``schedule``) a round of
        :func:`corrected_rollouts` (``n_corrected`` per sentence, rng ``seed + 2000 + stage``)
        joins the behavioural module's data (:data:`CORRECTIONS`).
    unbound_from : int, optional
        The stage from which the unbound behaviours are learned (default :data:`UNBOUND_FROM`;
        before it their sequences are left out of the behavioural module's data).
    progress : bool or tqdm bar
        A bar is advanced by the epochs.

    Returns
    -------
    ling, beh : RNNPB
    history : ndarray (epochs, 2)
        MSE of the linguistic and of the behavioural module per epoch (the behavioural one over
        the data of that stage).
    bound : list of str
        The bound sentences, in the order of the linguistic module's PB rows.
    rounds : list of dict
        Each correction round: ``after`` (stage), ``success`` (B,) and ``takeover`` (B,) of its
        rollouts, ``task`` (B,).
    """
    bound = lang.bound_sentences(unbound)
    ling, beh = modules(len(bound), seed)
    pairs = np.array([(i, lang.SENTENCES.index(s)) for i, s in enumerate(bound)])
    batch_l, batch_b = language_batch(bound), behaviour_batch(demos)
    opt_l, opt_b = nn.Adam(schedule[0][1]), nn.Adam(schedule[0][1])
    bar = progress if hasattr(progress, "update") else None
    cb = None
    if bar is not None:

        def cb(epoch, loss_l, loss_b):
            bar.update(1)  # returns None: training goes on

    hist, g, rounds = [], config.rng(seed + 7), []
    after = {int(i) for i in corrections_after}
    if after and not all(0 <= i < len(schedule) for i in after):
        raise ValueError(f"corrections_after must index the {len(schedule)} stages, got {after}")
    join = UNBOUND_FROM if unbound_from is None else int(unbound_from)
    if not 0 <= join < len(schedule):
        raise ValueError(f"unbound_from must index the {len(schedule)} stages, got {join}")
    unbound_rows = [lang.SENTENCES.index(x) for x in lang.check_sentences(list(unbound))]
    for i, (epochs, lr) in enumerate(schedule):
        opt_l.lr = opt_b.lr = lr
        stage_b = batch_b if i >= join else _without(batch_b, unbound_rows)
        hist.append(
            nn.fit_bound(ling, beh, batch_l, stage_b, opt_l, opt_b, epochs, pairs=pairs,
                         k_b=k_b, input_noise=(0.0, input_noise), pb_noise=(0.0, PB_NOISE),
                         pb_decay=PB_DECAY,
                         rng=g,
                         loss_kwargs=({}, {"mix": motor_mix()}) if MOTOR_MIX else None,
                         callback=cb, progress=progress is True)
        )  # fmt: skip
        if i in after:
            band = arm_prediction_rmse(beh, demos) if ARM_DEADBAND == "measured" else ARM_DEADBAND
            T = demos.perception.shape[1] - 1
            last = min(CORRECTIONS["last"], T // 2)
            ro = corrected_rollouts(beh, n_corrected, T, config.rng(seed + 2000 + i), float(band),
                                    first=min(CORRECTIONS["first"], last), last=last)  # fmt: skip
            batch_b = _join(batch_b, corrected_batch(ro))
            rounds.append({"after": i, **{k: ro[k] for k in ("success", "takeover", "task")}})
    return ling, beh, np.concatenate(hist), bound, rounds


def corrected_rollouts(
    beh: nn.RNNPB,
    n: int,
    n_steps: int,
    rng: np.random.Generator,
    arm_deadband: float = 0.0,
    *,
    first: int = CORRECTIONS["first"],
    last: int = CORRECTIONS["last"],
) -> dict:
    """``n`` rollouts of each of the 18 sentences by the behavioural module (from its own learned
    PB row of the sentence) in fresh scenes, the tutor taking over at a random step and finishing
    the behaviour (see :data:`CORRECTIONS`). One batched model step per time step.

    Returns ``perception`` (B, n_steps + 1, 26) scaled, ``poses`` (B, n_steps + 1, 3),
    ``objects`` (B, 3, 2) at the end, ``task`` (B,), ``takeover`` (B,): the step from which the
    tutor commands, ``success`` (B,) as judged by the world (the whole rollout), ``phase``
    (B,): the tutor's phase at the take-over.
    """
    n, n_steps = int(n), int(n_steps)
    first, last = int(first), int(last)
    if n < 1 or not 0 <= first <= last < n_steps:
        raise ValueError(
            f"need n >= 1 and 0 <= first <= last < n_steps, got n={n}, first={first}, "
            f"last={last}, n_steps={n_steps}"
        )
    tasks = sentence_tasks()
    task = np.repeat(np.arange(len(tasks)), n)
    worlds = fresh_scenes(task.size, rng)
    tutors = [
        O.ObjectsTutor(*tasks[k], SCENE, params=O.TutorParams.varied(rng, base=TUTOR)) for k in task
    ]
    k_over = rng.integers(first, last + 1, task.size)
    env = SceneBatch(worlds)
    agent = behaviour_agent(beh, beh.pb[task], arm_deadband=arm_deadband)
    agent.reset(env)
    obs = np.empty((task.size, n_steps + 1, O.N_OBS))
    poses = np.empty((task.size, n_steps + 1, 3))
    obs[:, 0], poses[:, 0] = env.sense(), [w.pose for w in worlds]
    phase = [""] * task.size
    for t in range(n_steps):
        cmd = np.array(agent.act(t, obs[:, t]), dtype=float)
        for b in np.flatnonzero(k_over <= t):
            if t == k_over[b]:
                phase[b] = tutors[b].take_over(worlds[b])
            cmd[b] = tutors[b](worlds[b])
        env.step(cmd)
        obs[:, t + 1], poses[:, t + 1] = env.sense(), [w.pose for w in worlds]
    ok = np.array([O.succeeded(w.events(), *tasks[k], SCENE) for w, k in zip(worlds, task)])
    return {
        "perception": O.to_unit(obs, SCENE),
        "poses": poses,
        "objects": np.stack([w.object_positions for w in worlds]),
        "task": task,
        "takeover": k_over,
        "success": ok,
        "phase": np.array(phase),
    }


def corrected_batch(rollouts: dict) -> nn.Batch:
    """The behavioural module's batch of :func:`corrected_rollouts`: next-step targets weighted
    as :func:`behaviour_weights` from the take-over on, 0 on the module's own steps before it."""
    x = rollouts["perception"]
    B, T = x.shape[0], x.shape[1] - 1
    w = behaviour_weights(T, B)
    w *= (np.arange(T)[None] >= rollouts["takeover"][:, None])[..., None]
    return nn.Batch(x[:, :-1], x[:, 1:], index=rollouts["task"], weights=w)


def _without(batch: nn.Batch, rows) -> nn.Batch:
    """``batch`` without the sequences whose PB row is in ``rows``."""
    k = ~np.isin(batch.index, rows)
    w = None if batch.weights is None else batch.weights[k]
    return nn.Batch(batch.inputs[k], batch.targets[k], batch.mask[k], batch.index[k], w)


def _join(a: nn.Batch, b: nn.Batch) -> nn.Batch:
    return nn.Batch(
        np.concatenate([a.inputs, b.inputs]),
        np.concatenate([a.targets, b.targets]),
        np.concatenate([a.mask, b.mask]),
        np.concatenate([a.index, b.index]),
        np.concatenate([a.weights, b.weights]),
    )


def recognise(ling: nn.RNNPB, sentences, iterations: int, lr: float = 0.1) -> np.ndarray:
    """PB regression of each sentence in the linguistic module (weights frozen); (n, 6)."""
    pb, _ = ling.regress_pb(
        language_batch(sentences), iterations=iterations, lr=lr, optimizer="adam"
    )
    return pb


# ---------------------------------------------------------------------------------------------
# acting in the world
# ---------------------------------------------------------------------------------------------
class SceneBatch(L.Env):
    """B objects scenes (one pymunk space each) stepped together as one world of B robots.

    The model is stepped once for all B robots (a batch); pymunk has no batch, so each scene is
    stepped in turn. ``summary()`` is the list of each scene's ``events()``.
    """

    command_name = "(v_left, v_right, arm_rate)"
    event_names = ("body_contact",)

    def __init__(self, worlds):
        worlds = list(worlds)
        if not worlds or not all(isinstance(w, ObjectsWorld) for w in worlds):
            raise TypeError("worlds must be a non-empty sequence of ObjectsWorld")
        self.envs = [L.ObjectsEnv(w) for w in worlds]
        self.worlds = worlds
        self.world = self
        self.B = len(worlds)
        e = self.envs[0]
        self.n_sense, self.n_command = e.n_sense, e.n_command
        self.sense_names, self.sense_groups = e.sense_names, e.sense_groups

    def sense(self) -> np.ndarray:
        return np.concatenate([e.sense() for e in self.envs])

    def step(self, command: np.ndarray) -> dict:
        ev = [e.step(command[i : i + 1]) for i, e in enumerate(self.envs)]
        return {"body_contact": np.concatenate([v["body_contact"] for v in ev])}

    def snapshot(self) -> dict:
        snaps = [e.snapshot() for e in self.envs]
        return {k: np.concatenate([s[k] for s in snaps]) for k in snaps[0]}

    def summary(self) -> list:
        return [e.summary() for e in self.envs]


def fresh_scenes(n: int, rng: np.random.Generator, scene: ObjectsScene | None = None):
    """``n`` fresh scenes from new random starts (``tasks.objects.varied_start``)."""
    sc = scene or SCENE
    out = []
    for _ in range(n):
        pose, objects = O.varied_start(rng, sc)
        out.append(ObjectsWorld(sc, pose, objects=objects))
    return out


def arm_prediction_rmse(beh: nn.RNNPB, demos: O.Demonstrations) -> float:
    """RMSE [rad] of the behavioural module's next-step arm angle on the demonstrations (each
    step read from the recorded perception, as in training)."""
    b = behaviour_batch(demos)
    y = beh.forward(b.inputs, index=b.index)["y"]
    lo, hi = observation_bounds(SCENE)
    err = (y[..., 25] - b.targets[..., 25]) * (hi[25] - lo[25])
    return float(np.sqrt(np.mean(err**2)))


def behaviour_agent(
    beh: nn.RNNPB, pb: np.ndarray, scene: ObjectsScene | None = None, arm_deadband: float = 0.0
):
    """The behavioural module as an agent: scaled sensation in, predicted perception → command
    (the arm's servo with the soft dead band ``arm_deadband`` [rad])."""
    sc = scene or SCENE
    return L.ModelAgent(
        beh,
        to_input=lambda s: O.to_unit(s, sc),
        to_command=lambda y, s: O.command_from_prediction(y, s, sc, arm_deadband=arm_deadband),
        pb=np.atleast_2d(pb),
        name="behaviour module",
    )


def act(
    beh: nn.RNNPB,
    pb: np.ndarray,
    sentences,
    n_steps: int,
    rng: np.random.Generator,
    arm_deadband: float = 0.0,
):
    """Each PB row drives the behavioural module in its own fresh scene for ``n_steps``
    (``arm_deadband``: see ``behaviour_agent``; the experiment passes ``arm_prediction_rmse``).

    Returns ``(episode, success (n,) bool)``; success as judged by the world's events.
    """
    return _act(beh, pb, sentence_tasks(sentences), n_steps, rng, arm_deadband)


def _act(beh, pb, tasks, n_steps, rng, arm_deadband):
    """:func:`act` on ``(behaviour, target)`` tasks, which may repeat."""
    pb = np.atleast_2d(pb)
    if pb.shape[0] != len(tasks):
        raise ValueError(f"pb must have one row per sentence ({len(tasks)}), got {pb.shape[0]}")
    env = SceneBatch(fresh_scenes(len(tasks), rng))
    ep = L.run(behaviour_agent(beh, pb, arm_deadband=arm_deadband), env, n_steps)
    ok = np.array([O.succeeded(ev, b, t) for ev, (b, t) in zip(ep.final, tasks, strict=True)])
    return ep, ok


# ---------------------------------------------------------------------------------------------
# the PB grid
# ---------------------------------------------------------------------------------------------
def labels(sentences=lang.SENTENCES) -> tuple[np.ndarray, np.ndarray]:
    """Verb (0 point, 1 push, 2 hit) and object (0 left/red, 1 centre/blue, 2 right/green)."""
    vn = [lang.parse(s) for s in sentences]
    return (
        np.array([lang.VERBS.index(v) for v, _ in vn]),
        np.array([lang.object_of(n) for _, n in vn]),
    )


def synonym_distance_ratio(pb: np.ndarray, sentences=lang.SENTENCES) -> float:
    """Mean PB distance of synonymous sentences (same verb, the colour and the place of one
    object) over the mean distance of sentences with the same verb and different objects."""
    verb, obj = labels(sentences)
    D = np.linalg.norm(pb[:, None] - pb[None], axis=-1)
    i, j = np.triu_indices(len(sentences), 1)
    same_verb = verb[i] == verb[j]
    syn = same_verb & (obj[i] == obj[j])
    other = same_verb & (obj[i] != obj[j])
    return float(D[i[syn], j[syn]].mean() / max(D[i[other], j[other]].mean(), 1e-12))


FACTORS = ("verb", "object", "word", "rest")


def factor_shares(pb: np.ndarray, sentences=lang.SENTENCES) -> dict:
    """Which factor of the sentences each principal component of the PBs carries (our
    diagnostic, an analysis of variance per component).

    Each component's variance over the sentences is split, by sequential least squares on the
    factors' indicator columns, into the share explained by the **verb**, then by the **object**
    (the three objects, each named by a colour and a place), then by the **word** within the
    synonym pair (colour or place, given the object), and the **rest** (what the verb and the
    noun explain only together, and noise). For the balanced 18 sentences the three factors are
    orthogonal and the order does not matter; for a subset (e.g. the 14 bound ones) it does.

    Returns ``variance`` (k,): each component's share of the PBs' variance; ``verb``,
    ``object``, ``word``, ``rest`` (k,): the shares of that component's variance; ``total``:
    the same four shares of the whole variance (all components); and ``level_shape``: for the
    verb and the object, the ratio of the second to the first singular value of the factor's
    three level means (0 when the levels lie on a line, which one component can hold; near 1
    when they form an equilateral triangle, which needs a plane).
    """
    pb = np.asarray(pb, dtype=float)
    vn = [lang.parse(s) for s in lang.check_sentences(list(sentences))]
    if pb.ndim != 2 or pb.shape[0] != len(vn):
        raise ValueError(f"pb must have one row per sentence ({len(vn)}), got {pb.shape}")
    verb, obj = labels(sentences)
    noun = np.array([lang.NOUNS.index(n) for _, n in vn])
    X = pb - pb.mean(0)
    _, s, Vt = np.linalg.svd(X, full_matrices=False)
    Z = X @ Vt.T
    var = s**2 / max(float((s**2).sum()), 1e-300)

    def dummies(g):
        return [(g == k).astype(float) for k in np.unique(g)[1:]]

    def explained(cols):
        A = np.column_stack([np.ones(len(pb))] + cols)
        coef, *_ = np.linalg.lstsq(A, Z, rcond=None)
        return (((A @ coef) - Z.mean(0)) ** 2).sum(0)

    total = (Z**2).sum(0)
    s_v = explained(dummies(verb))
    s_vo = explained(dummies(verb) + dummies(obj))
    s_vn = explained(dummies(verb) + dummies(noun))
    parts = np.stack([s_v, s_vo - s_v, s_vn - s_vo, total - s_vn])
    out = {"variance": var}
    safe = np.where(total > 0, total, 1.0)
    for name, p in zip(FACTORS, parts, strict=True):
        out[name] = p / safe
    out["total"] = dict(
        zip(FACTORS, (parts.sum(1) / max(total.sum(), 1e-300)).tolist(), strict=True)
    )

    def shape(g):
        M = np.array([pb[g == k].mean(0) for k in np.unique(g)])
        sv = np.linalg.svd(M - M.mean(0), compute_uv=False)
        return float(sv[1] / sv[0]) if sv[0] > 0 else 0.0

    out["level_shape"] = {"verb": shape(verb), "object": shape(obj)}
    return out


def grid_point(pb: np.ndarray, i: int, use=None, sentences=lang.SENTENCES) -> np.ndarray:
    """The PB a verb × noun grid predicts for sentence ``i`` from the other rows of ``pb``: the
    mean of ``pb(v n') + pb(v' n) − pb(v' n')`` over the other verbs ``v'`` and nouns ``n'``
    whose three sentences are all in ``use`` (a boolean mask over ``sentences``; default every
    row but ``i``). Not clipped: a grid point may lie outside the unit cube."""
    sentences = list(sentences)
    pb = np.asarray(pb, dtype=float)
    if pb.ndim != 2 or pb.shape[0] != len(sentences):
        raise ValueError(f"pb must have one row per sentence ({len(sentences)}), got {pb.shape}")
    use = np.ones(len(sentences), bool) if use is None else np.asarray(use, bool).copy()
    use[i] = False
    row = {s: k for k, s in enumerate(sentences)}
    v, n = lang.parse(sentences[i])
    preds = []
    for v2 in lang.VERBS:
        for n2 in lang.NOUNS:
            if v2 == v or n2 == n:
                continue
            ks = [row.get(f"{v} {n2}"), row.get(f"{v2} {n}"), row.get(f"{v2} {n2}")]
            if None in ks or not all(use[k] for k in ks):
                continue
            preds.append(pb[ks[0]] + pb[ks[1]] - pb[ks[2]])
    if not preds:
        raise ValueError(f"no complete verb × noun rectangle for {sentences[i]!r} in use")
    return np.mean(preds, axis=0)


#: points along each segment of :func:`unbound_chain` (our choice: both ends and 3 between)
CHAIN_POINTS = 5


def unbound_chain(
    beh: nn.RNNPB,
    pb_recognised: np.ndarray,
    unbound,
    seeds,
    n_steps: int = N_STEPS,
    arm_deadband: float = 0.0,
    n_points: int = CHAIN_POINTS,
) -> dict:
    """Where the chain words → PB → behaviour breaks for each unbound sentence (our diagnostic).

    Three PBs per unbound sentence: (a) the behavioural module's own *learned* PB (it learned
    that behaviour, unbound), (b) its grid point :func:`grid_point` from the behavioural
    module's *bound* PBs alone (clipped into the unit cube, where a PB can be), and (c) the PB
    the linguistic module recognises (``pb_recognised``, one row per sentence of
    ``SENTENCES``). Distances are Euclidean, in units of the bound behavioural PBs' mean
    nearest-neighbour spacing. Along the segments (a) → (c), (b) → (c) and (a) → (b),
    ``n_points`` evenly spaced PBs (both ends included) drive the behavioural module in fresh
    scenes, one batched trial per point, for each rng seed in ``seeds`` (one scene draw each).

    Returns ``sentences`` (the unbound ones), ``a``, ``b``, ``b_raw`` (unclipped), ``c``
    (k, 6); ``spacing``; ``d_ab``, ``d_ac``, ``d_bc`` (k,) in spacing units; ``t``
    (n_points,); ``success`` {segment: (k, n_points) int, successes over the draws};
    ``draws``.
    """
    S = list(lang.SENTENCES)
    unbound = [s for s in S if s in set(unbound)]
    if not unbound:
        raise ValueError("unbound must name sentences of SENTENCES")
    seeds = list(seeds)
    is_b = np.array([s not in unbound for s in S])
    P = beh.pb
    ii = [S.index(s) for s in unbound]
    a = P[ii]
    b_raw = np.array([grid_point(P, i, use=is_b) for i in ii])
    b = np.clip(b_raw, 0.0, 1.0)
    c = np.asarray(pb_recognised, dtype=float)[ii]
    Pb = P[is_b]
    D = np.linalg.norm(Pb[:, None] - Pb[None], axis=-1)
    np.fill_diagonal(D, np.inf)
    spacing = float(D.min(1).mean())
    t = np.linspace(0.0, 1.0, int(n_points))
    segs = {"a-c": (a, c), "b-c": (b, c), "a-b": (a, b)}
    pbs = np.concatenate([p0[:, None] + t[None, :, None] * (p1 - p0)[:, None]
                          for p0, p1 in segs.values()])  # fmt: skip
    k = len(unbound)
    rows = pbs.reshape(-1, P.shape[1])
    tasks = [lang.parse(unbound[j % k]) for j in range(len(segs) * k) for _ in t]
    ok = np.zeros(rows.shape[0], int)
    for sd in seeds:
        ok += _act(beh, rows, tasks, n_steps, config.rng(sd), arm_deadband)[1]
    ok = ok.reshape(len(segs), k, t.size)

    def dist(x, y):
        return np.linalg.norm(x - y, axis=1) / spacing

    return {
        "sentences": unbound,
        "a": a,
        "b": b,
        "b_raw": b_raw,
        "c": c,
        "spacing": spacing,
        "d_ab": dist(a, b),
        "d_ac": dist(a, c),
        "d_bc": dist(b, c),
        "t": t,
        "success": dict(zip(segs, ok, strict=True)),
        "draws": len(seeds),
    }


def pb_grid(pb: np.ndarray, seed: int, sentences=lang.SENTENCES) -> dict:
    """The PB vectors on their first two principal components, and leave-one-out linear probes
    of verb and object there (Fig. 7). Returns ``pcs`` (n, 2), ``pca``, ``verb``, ``noun``
    (ProbeResults), ``synonym_ratio``."""
    p = analysis.pca(pb, n_components=2)
    Z = p.transform(pb)
    verb, obj = labels(sentences)
    n = len(sentences)
    g = config.rng(seed)
    pv = analysis.probe(Z, verb, rng=g, n_folds=n)
    po = analysis.probe(Z, obj, rng=g, n_folds=n)
    return {
        "pcs": Z,
        "pca": p,
        "verb": pv,
        "noun": po,
        "synonym_ratio": synonym_distance_ratio(pb, sentences),
    }


# ---------------------------------------------------------------------------------------------
# one condition, and the whole experiment
# ---------------------------------------------------------------------------------------------
#: the trainings of :func:`run`, each one task of its sweep: name -> the sentences left unbound.
#: ``book`` and ``quick`` train the first; ``paper`` all four (the three held-out sets of
#: ``tasks.language.HELDOUT_SETS``, and 8 sentences removed).
CONDITIONS: dict[str, tuple[str, ...]] = {
    "set 0": lang.HELDOUT_SETS[0],
    "set 1": lang.HELDOUT_SETS[1],
    "set 2": lang.HELDOUT_SETS[2],
    "8 removed": lang.REMOVED_8,
}


def condition_tasks(scale: str, seed: int) -> list[dict]:
    """The sweep's tasks at ``scale``: one :func:`train_condition` call per condition of
    :data:`CONDITIONS` that the scale trains (what a ``cache_dir`` holds)."""
    scale = config.check_scale(scale)
    names = list(CONDITIONS) if scale == "paper" else ["set 0"]
    return [dict(condition=c, scale=scale, seed=int(seed)) for c in names]


def train_condition(condition: str, scale: str, seed: int, *, progress=False) -> dict:
    """Train both modules of one condition of :data:`CONDITIONS` at ``scale`` and recognise the
    18 sentences (one task of :func:`run`'s sweep; the demonstrations from ``seed``, and the
    rounds of corrected rollouts of the scale's ``corrections_after``).

    Returns ``{"language", "behaviour"}`` (each ``{"arrays", "meta"}``, the module's checkpoint),
    ``"history"``, ``"bound"``, ``"pb"`` (the recognised PBs, (18, 6)), ``"corrections"`` (the
    rounds of :func:`train`), and the task's own
    ``"seconds"`` and ``"cpu_seconds"`` (:func:`seqbook.config.clocked`). ``progress``: an epoch
    bar on stderr (``True``) or a tqdm bar to advance (only for a run in this process; a sweep
    never passes it).
    """
    if condition not in CONDITIONS:
        raise ValueError(f"condition must be one of {list(CONDITIONS)}, got {condition!r}")
    s = _settings(config.check_scale(scale))
    with config.clocked() as clock:
        demos = demonstrations(s["n_demo"], seed, s["n_steps"])
        out = _train_condition(demos, condition, s, seed, progress)
    return {**out, **clock}


def _train_condition(demos, condition: str, s: dict, seed: int, progress) -> dict:
    """:func:`train_condition` on demonstrations already made (training and recognition under one
    BLAS thread: ``config.one_blas_thread``)."""
    with config.one_blas_thread():
        ling, beh, hist, bound, rounds = train(
            demos, CONDITIONS[condition], s["schedule"], seed=seed,
            corrections_after=s["corrections_after"], n_corrected=s["n_corrected"],
            progress=progress,
        )  # fmt: skip
        pb = recognise(ling, lang.SENTENCES, s["rec_iter"])
    (la, lm), (ba, bm) = ling.to_checkpoint(), beh.to_checkpoint()
    return {
        "language": {"arrays": la, "meta": lm},
        "behaviour": {"arrays": ba, "meta": bm},
        "history": hist,
        "bound": list(bound),
        "pb": pb,
        "corrections": rounds,
    }


def condition(demos, out: dict, condition: str, s: dict, seed: int) -> dict:
    """One trained condition (:func:`train_condition`'s ``out``) acted out in the world: each
    recognised sentence's PB drives the behavioural module in closed loop."""
    ling = nn.RNNPB.from_checkpoint(out["language"]["arrays"], out["language"]["meta"])
    beh = nn.RNNPB.from_checkpoint(out["behaviour"]["arrays"], out["behaviour"]["meta"])
    pb = np.asarray(out["pb"])
    band = arm_prediction_rmse(beh, demos) if ARM_DEADBAND == "measured" else float(ARM_DEADBAND)
    ep, ok = act(beh, pb, lang.SENTENCES, s["n_steps"], config.rng(seed + 1000), band)
    unbound = CONDITIONS[condition]
    is_unbound = np.array([x in unbound for x in lang.SENTENCES])
    return {
        "ling": ling,
        "beh": beh,
        "history": np.asarray(out["history"]),
        "bound": list(out["bound"]),
        "pb": pb,
        "episode": ep,
        "success": ok,
        "unbound": is_unbound,
        "arm_deadband": band,
    }


#: ``quick``'s training (one demonstration per sentence, 120 steps): 2000 Adam epochs, enough for
#: the figures to show a learned network (measured 2026-12-18, seed 0: RMSE 0.019 / 0.022, 5 / 14
#: bound and 1 / 4 unbound sentences carried out after recognition; the whole run 27 CPU s). The
#: 30 epochs of before learned nothing (RMSE 0.25 / 0.19, 0 / 18, every robot still at its start).
QUICK_SCHEDULE = [(1500, 0.01), (500, 0.003)]
#: ``quick``'s PB-regression steps per sentence (book: :data:`REC_ITERATIONS`)
QUICK_REC_ITERATIONS = 200


def _settings(scale: str) -> dict:
    return config.by_scale(
        dict(n_demo=1, n_steps=120, schedule=QUICK_SCHEDULE, rec_iter=QUICK_REC_ITERATIONS,
             corrections_after=(0,), n_corrected=1),
        dict(n_demo=3, n_steps=N_STEPS, schedule=[(3000, 0.01), (2000, 0.003), (500, 0.001),
                                                  (500, 0.001)],
             rec_iter=REC_ITERATIONS, corrections_after=(0, 1, 2), n_corrected=CORRECTIONS["n"]),
        dict(n_demo=3, n_steps=N_STEPS, schedule=[(30000, 0.01), (15000, 0.003),
                                                  (5000, 0.001)], rec_iter=REC_ITERATIONS,
             corrections_after=(0, 1), n_corrected=CORRECTIONS["n"]),
        scale,
    )  # fmt: skip


def run(
    scale: str = "book",
    seed: int = 0,
    progress: bool = True,
    *,
    jobs: int = 1,
    scheduler=None,
    cache_dir=None,
) -> Result:
    """All measurements of chapter 09 at ``scale`` (see the module docstring).

    ``quick`` trains 2000 epochs on one demonstration per sentence (:data:`QUICK_SCHEDULE`); ``book`` trains 6000 epochs from 3
    demonstrations of each sentence, with rounds of corrected rollouts (3 per sentence) joining
    the data after stages of the schedule (``corrections_after``); ``paper`` trains the
    published 50 000 (two rounds) and adds the three
    held-out sets and the 8-removed condition (4 trainings: hours).

    The trainings (:func:`condition_tasks`) are one :func:`seqbook.parallel.sweep` of
    :func:`train_condition` (``jobs`` processes, or a Dask ``scheduler``; ``cache_dir`` keeps
    every finished training, so an interrupted ``paper`` run resumes from the command line). With
    one job, no scheduler and no cache they run in this process under an epoch bar. Acting in
    the world follows, in this process. The result does not depend on ``jobs``.
    """
    scale = config.check_scale(scale)
    s = _settings(scale)
    tasks = condition_tasks(scale, seed)
    demos = demonstrations(s["n_demo"], seed, s["n_steps"])
    if jobs == 1 and scheduler is None and cache_dir is None:
        bar = None
        if progress:
            from tqdm import tqdm  # text on stderr: it shows in a notebook and in its export

            epochs = len(tasks) * sum(e for e, _ in s["schedule"])
            bar = tqdm(total=epochs, desc="tani2014_language", unit="epoch", mininterval=1.0)
        trained = []
        for t in tasks:
            with config.clocked() as clock:
                out = _train_condition(demos, t["condition"], s, seed, bar if bar else False)
            trained.append({**out, **clock})
        if bar is not None:
            bar.close()
    else:
        from seqbook.parallel import sweep

        trained = sweep(train_condition, tasks, n_jobs=jobs, scheduler=scheduler,
                        cache_dir=cache_dir, progress=progress,
                        desc="tani2014_language: training")  # fmt: skip
    outs = {t["condition"]: o for t, o in zip(tasks, trained, strict=True)}
    main = condition(demos, outs["set 0"], "set 0", s, seed)
    res = Result()
    m = res.metrics
    hist = main["history"]
    m["lang_rmse"] = float(np.sqrt(hist[-1, 0]))
    m["behav_rmse"] = float(np.sqrt(hist[-1, 1]))
    ok, unb = main["success"], main["unbound"]
    m["success_bound"] = int(ok[~unb].sum())
    m["success_unbound"] = int(ok[unb].sum())
    grid = pb_grid(main["pb"], seed)
    m["pb_verb_probe_accuracy"] = grid["verb"].test_accuracy
    m["pb_noun_probe_accuracy"] = grid["noun"].test_accuracy
    m["synonym_distance_ratio"] = grid["synonym_ratio"]
    m["heldout_sets"] = None
    m["success_unbound_when_8_removed"] = None
    if scale == "paper":
        sets = [int(ok[unb].sum())]
        for name in ("set 1", "set 2"):
            c = condition(demos, outs[name], name, s, seed)
            sets.append(int(c["success"][c["unbound"]].sum()))
        m["heldout_sets"] = sets
        c8 = condition(demos, outs["8 removed"], "8 removed", s, seed)
        m["success_unbound_when_8_removed"] = int(c8["success"][c8["unbound"]].sum())

    # generation from the behaviour module's own learned PBs (the module alone, no language)
    _, ok_learned = act(
        main["beh"], main["beh"].pb, lang.SENTENCES, s["n_steps"], config.rng(seed + 1000),
        main["arm_deadband"],
    )  # fmt: skip
    ep = main["episode"]
    res.arrays.update(
        history=hist,
        sentences=np.array(lang.SENTENCES),
        unbound=unb,
        success=ok,
        success_from_learned_pb=ok_learned,
        arm_deadband=np.array(main["arm_deadband"]),
        pb_recognised=main["pb"],
        pb_language=main["ling"].pb,
        pb_behaviour=main["beh"].pb,
        pcs=grid["pcs"],
        pca_components=grid["pca"].components,
        pca_mean=grid["pca"].mean,
        explained_variance_ratio=grid["pca"].explained_variance_ratio,
        demo_perception=demos.perception,
        demo_poses=demos.poses,
        demo_objects=demos.objects,
        demo_task=demos.task,
        poses=ep.world["pose"],
        arm_angle=ep.world["arm_angle"],
        objects=ep.world["objects"],
        sensation=ep.sensation,
        prediction=ep.agent["y"],
        events=np.array([{k: sorted(v) for k, v in e.items() if isinstance(v, set)}
                         for e in ep.final], dtype=object),
    )  # fmt: skip
    rounds = outs["set 0"]["corrections"]
    res.arrays["corrected_success"] = np.array([np.asarray(r["success"]) for r in rounds])
    res.arrays["corrected_takeover"] = np.array([np.asarray(r["takeover"]) for r in rounds])
    res.arrays["train_seconds"] = np.array([o["seconds"] for o in trained])
    res.arrays["train_cpu_seconds"] = np.array([o["cpu_seconds"] for o in trained])
    res.models = {"language": main["ling"], "behaviour": main["beh"]}
    res.bound = main["bound"]
    _add_claims(res, scale)
    return res


def _add_claims(res: Result, scale: str) -> None:
    m = res.metrics
    res.add_claim(
        "The linguistic module learns the bound sentences to a small error",
        f"RMSE {LANG_RMSE_PAPER}",
        round(m["lang_rmse"], 4),
        m["lang_rmse"] <= 2 * LANG_RMSE_PAPER,
        id="lang_rmse_small",
        source="Tani 2014, §III-B",
        criterion=f"final RMSE over the 9 word outputs ≤ 2 × {LANG_RMSE_PAPER}",
    )
    res.add_claim(
        "The behavioural module learns the 54 demonstrations to a small error",
        f"RMSE {BEHAV_RMSE_PAPER}",
        round(m["behav_rmse"], 4),
        m["behav_rmse"] <= 2 * BEHAV_RMSE_PAPER,
        id="behav_rmse_small",
        source="Tani 2014, §III-B",
        criterion=f"final (weighted) RMSE over the 26 outputs ≤ 2 × {BEHAV_RMSE_PAPER}",
    )
    res.add_claim(
        "The robot carries out every bound sentence, recognised by PB regression",
        "correct actions for all 18 sentences",
        f"{m['success_bound']} / 14",
        m["success_bound"] == 14,
        id="bound_sentences_carried_out",
        source="Tani 2014, §III-B",
        criterion="14 / 14: the world's events show the right act on the right object, nothing else",
    )
    res.add_claim(
        "The robot carries out the 4 sentences never bound to their behaviour",
        "correct actions for the 4 unbound sentences",
        f"{m['success_unbound']} / 4",
        m["success_unbound"] == 4,
        id="unbound_sentences_carried_out",
        source="Tani 2014, §III-B, Fig. 7",
        criterion="4 / 4 judged by the world's events",
    )
    grid_ok = min(m["pb_verb_probe_accuracy"], m["pb_noun_probe_accuracy"]) >= PROBE_MIN
    res.add_claim(
        "The recognised PBs form a verb × noun grid on their first two principal components",
        "a 2-D grid: one dimension for verbs, one for nouns",
        {"verb": round(m["pb_verb_probe_accuracy"], 3),
         "noun": round(m["pb_noun_probe_accuracy"], 3)},
        grid_ok,
        id="pb_grid",
        source="Tani 2014, §III-B, Fig. 7",
        criterion=f"leave-one-out linear probes on PC 1-2 of the 18 PBs: verb and object ≥ {PROBE_MIN}",
    )  # fmt: skip
    res.add_claim(
        "Synonymous sentences (the colour and the place of one object) lie close together",
        "sentences with synonymous nouns appear close",
        round(m["synonym_distance_ratio"], 3),
        m["synonym_distance_ratio"] < SYNONYM_RATIO_MAX,
        id="synonyms_together",
        source="Tani 2014, §III-B, Fig. 7",
        criterion=f"mean PB distance of synonyms / of same-verb other-object pairs < {SYNONYM_RATIO_MAX}",
    )
    at_paper = scale == "paper"
    sets = m["heldout_sets"]
    res.add_claim(
        "The generalisation holds for 3 different sets of 4 unbound sentences",
        "the same generalisation in every case",
        sets if at_paper else "not run below paper scale",
        bool(at_paper and all(k == 4 for k in sets)),
        id="heldout_sets_generalise",
        source="Tani 2014, §III-B",
        criterion="4 / 4 unbound sentences carried out for each of HELDOUT_SETS (paper scale only)",
    )
    s8 = m["success_unbound_when_8_removed"]
    res.add_claim(
        "With 8 sentences removed from the bound learning the generalisation is lost",
        "lost when more than four sentences are removed",
        f"{s8} / 8" if at_paper else "not run below paper scale",
        bool(at_paper and s8 < 4),
        id="removing_8_loses_generalisation",
        source="Tani 2014, §III-B",
        criterion="fewer than 4 of the 8 unbound sentences carried out (paper scale only)",
    )
