"""Chapter 10: a functional hierarchy from multiple timescales (Tani 2014, §II-B and §III-C,
after Yamashita & Tani 2008).

The humanoid learns five tasks, each a chain of behaviour primitives (reach and grasp, up–down,
left–right, forward–backward, clap, touch) from home and back, with the object at five positions
2 cm apart. One MTRNN learns them all: slow context units (τ = 70; two of them hold the
intention as their initial state), fast context units (τ = 5) and two softmax I/O groups
(τ = 2) that read and predict the Kohonen codes of vision (6×6) and proprioception (8×8). The
network acts in the world through :class:`seqbook.loop.SOMCoding` and the runner; every task is
judged from the world's record (primitive sequence and repetition counts,
:mod:`seqbook.tasks.mtrnn_tasks`), never from the network's prediction.

Then: the measured timescales of slow and fast units; two novel tasks learned by retraining only
the higher network — every weight to or from a slow unit, the slow biases and two new intention
rows (``HIGHER_TOP_DOWN``), re-drawn first (``NOVEL_REDRAW``; the new rows' start:
``NOVEL_C0``) and then trained with the closed-loop mix ramped up from teacher forcing
(``NOVEL_RAMP``) — everything else
frozen, and shown to be unchanged; the τ-ratio sweep of Fig. 12 (through
:func:`seqbook.parallel.sweep`); noise on the slow units ("fluid compositionality").

What limits the novel tasks, measured (seed 0, `book`, the present maps; the basic network's
best loss 0.091, 23 / 25 in the world; tasks 6 / 7 out of 5 positions each). Two controls need
no closed loop and are metrics of every run: the taught joints through the maps, replayed in
the world (``novel_coded_replay_success``: 4 / 4, the ceiling), and the network's own one-step
predictions on the taught runs, replayed the same way (``novel_prediction_replay_success``).

* *Not the loop.* The higher network retrained alone (this module) does 1 / 1 in the world
  and its own predictions replayed also 1 / 1: its fit fails before any loop. The whole
  network trained on tasks 6 and 7 (nothing frozen; a diagnostic upper bound, loss 0.079) has
  predictions that replay at 4 / 4, the ceiling, and acts at 3 / 4 with its own prediction fed
  back entirely (mix 1) and at 2 / 2 in the loop (``ACT_MIX`` 0.9); there the loop costs. In
  the loop the arm reaches the decoded targets exactly (proprioception never disagrees with the
  prediction); only the sight of the box does: 0.017-0.027 per step in its failed runs, 0.007-
  0.010 in those that succeed (the vision code's own error: 0.010).
* *Not the protocol.* The same re-drawn higher network, retrained alone by the same schedule
  (``NOVEL_RAMP``, 5000 epochs, lower and I/O frozen) on *known* tasks 1 and 2 (10 new rows,
  like the novel set), reaches a best loss of 0.144 and does 9 / 10 in the world (its
  predictions replayed: 10 / 10); on tasks 3 and 5, the pieces of task 7: 0.089, 9 / 10.
* *The frozen lower network does not take the new orders.* Teacher-forced (the demonstration as
  input, mix 0) this module's novel network has a mean KL per step of 0.77 (at 0.9: 1.65);
  the higher network trained teacher-forced throughout its 5000 epochs is still at 0.36
  (0.647 → 0.358, falling by 0.005 over the last 500; the whole network: 0.086). Per step
  that fit is highest after the new transitions — task 6's left–right after up–down 0.50,
  its return home 0.67; task 7's release 0.64 and the touch after it 0.74 (the reaches: 0.44
  and 0.21) — and this module's network at 0.9 has 2.3 in task 6's left–right and 4.7 in
  task 7's touch against 0.78 and 0.54 in the reaches. The primitives the
  basic training left in the lower network are reused in the orders it was taught (tasks 1
  and 2 re-learned), not in new ones: the paper's reuse does not hold for our basic network
  within the paper's 5000 epochs. Three times as long (15 000 novel epochs, the ramp over
  the first half; measured, not adopted) the best loss falls only to 1.41 (from 1.65): task
  6's predictions then replay at 4 / 5, the ceiling, but it acts at 1 / 5 in the loop (the
  whole network's pattern), and task 7's at 1 / 5, 0 in the loop (no touch after the
  release). A measured reason: the slow states at which the basic
  network begins left–right (task 2, after its grasp) and the touch (task 5, from home) lie
  1.2-1.9 and 1.75-1.93 (norm of the 20 slow activations, per position) from those at the
  end of task 1's up–down cycles and of task 3's release, 31-50 steps at the fastest the slow
  activations move in the basic runs (their 99th percentile, 0.039 per step; median 0.016),
  while a transition takes a few steps. The slow code calls a primitive from a region of its
  own task's time course, not from one place per primitive. A jump there, set by hand, does
  steer the frozen lower network: in the world, the slow potentials of a task-3 run set, when
  its release ends (the teaching step), to those of task 5's teaching run at its touch, and
  the run goes on with the touch at 4 of 5 positions (``G FB FB FB R TL``, task 7 itself);
  those of a task-1 run set after its up–down cycles to task 2's at its first left–right,
  and left–right follows at 2 of 5 (``G UD UD UD LR LR``, ``... FB LR``; the other three
  release first). So the lower network holds the pieces of both novel chains; the higher
  network, whose units move at most 0.039 per step, does not get from one task's slow region
  to another's in the few steps of a transition.
* *Where task 7 leaves the tutor, in the world* (2026-12-18, session 12; seed 0, `book`, this
  module's novel network, loss 1.65, the world read by ``read_symbols`` step by step). The
  grasp, the three forward–backward cycles and the release are right at all 5 positions
  (``G FB FB FB R`` each time, every symbol within 6 steps of the tutor's); the first departure
  is always the transition release → touch: no touch at 2 positions, a re-grasp (``G R``) at
  one, two right-hand touches at one, the touch at one (the success). The arm stays within
  0.13 (worst scaled joint) of the tutor through the reach, the cycles and the release and
  leaves it in the touch (up to 0.58; at 3 positions first beyond 0.1 there, steps 115-127). In the basic set a
  touch only ever follows the start: task 5's hover begins at home, task 7's at the release
  posture, 0.59-0.67 away (norm of the 8 scaled arm joints; the 8 × 8 map's prototypes lie
  0.088 apart, median). The postures of task 7's hover and touch lie up to 0.07-0.10 from
  every posture of the basic set (median 0.03-0.08; those of its cycles 0.02-0.05, median
  0.01-0.02), and every step of it is won by a map cell some basic step also wins: its
  postures are within about one cell of the repertoire, the movement from the release to
  above the box was never taught. The coded replay of task 7's teaching (the maps' ceiling)
  succeeds at 4 of 5 positions (the fifth re-grasps the box); its one-step predictions
  replayed 1 of 5. Teacher-forced, its KL per step is 0.42 in the reach, 0.49 in the cycles,
  1.17 in the release, 1.91 in the touch, 1.28 going home (at ``TRAIN_MIX``: 0.54, 0.78,
  1.85, 4.69, 4.88). The paper's text names the novel tasks' pieces as primitives learned
  before, in new orders; whether its touch was ever taught from a posture like the one after
  a release (its Fig. 9) we cannot read. Ours was not, and the frozen lower network does it
  only when its slow units are set to task 5's (below, 4 of 5).
* *What the paper's task 7 asks, and what our tutor does* (2026-12-18, session 13). Tani
  2014, §III-C, describes task 7 as three forward–backward cycles of the object, then a touch
  of the object with one hand, and at the end the return home; it mentions no return home
  between the cycles and the touch, and no release (which a one-handed touch of a box held in
  both hands needs). The text names the basic primitives only by example — reaching, UD, LR,
  FB, and the clap, the one primitive without the object, in its task 5 (our task 4) — and
  the touch is not among them; since the novel tasks are said to recombine primitives learned
  before, a touch must be in one of the basic chains of its Fig. 9, which we do not have, and
  from which posture it starts there cannot be read. Our tutor's task 7 is ``approach grasp
  (move_forward move_backward) × 3 release hover touch_left home``: the hover starts where the
  release left the hands, 1.04-1.15 rad (worst arm joint) from ``HOME`` (scaled norm 0.61-
  0.67), never from home; task 5's hover starts at ``HOME`` itself. So the tutor follows the
  paper's wording (no home in between) and is kept; the fast network has never made a touch
  from the released posture, and that is why task 7 fails where it does (above). A remedy that
  taught this transition in the basic set would no longer test reuse. A diagnostic, not the
  paper's task (measured, session 13; the module's draw and a second, seed 100): task 7 taught
  with a return home between the release and the hover, so that its touch starts from home as
  task 5's does, the same novel protocol: best loss 12.4 and 6.3 (against 1.65 and 2.63 with
  our task 7 on the same draws; the training collapses, last 500 epochs' median 16.9 and 11.5),
  in the world [0, 0] both times, task 6 with it. A touch from the taught start does not make
  the chain learnable; a return home mid-run is a junction no basic run has either (home
  always ends one), and the novel training is as fragile as it is slow.
* *Where task 6 leaves the tutor, in the world* (session 13; seed 0, `book`, this module's
  novel network, loss 1.65; the first wrong symbol per position). Position 0: after two
  up–downs (``G UD UD FB LR``; the maps' own replay also counts two there, ``G UD UD LR LR LR
  R``: the ceiling's miss); 1: after one left–right, the release (``G UD UD UD LR R``); 2:
  right; 3: a forward–backward where left–right should begin (``G UD UD UD FB LR R``); 4: the
  release where left–right should begin (``G UD UD UD R``, task 1's own ending). Up–down is
  right at 4 / 5 positions, and 3 of the 4 failures begin at the junction up–down →
  left–right or one cycle after it. That junction is in no basic task (the basic set's
  transitions: reach → UD / LR / FB, UD / LR / FB → release, release → home, CL → home, TL →
  home), but unlike task 7's touch the movement is not new: where task 6's left–right begins,
  the arm is 0.036-0.095 (scaled norm) from task 2's at its first left–right (after the
  grasp), about one cell of the 8 × 8 map (0.088), and 0.04-0.17 from task 1's at its release
  onset — the place where the basic network goes on with the release. Teacher-forced, the KL
  per step in task 6 is 0.64 in the reach, 0.58 in the up–downs, 1.01 in the left–rights,
  1.29 in the release and 1.57 going home (at ``TRAIN_MIX``: 0.78, 1.00, 2.25, 2.92, 3.68). Task
  6 fails at the choice of the next primitive, the higher network's work; task 7 at a
  movement the lower network never made.
* *Four more open choices of the novel phase* (session 13; seed 0, `book`, the basic network
  of best loss 0.091, the module's draw of the novel phase, 5000 epochs; the rule, set before
  the runs: a choice is adopted only if its best novel loss at ``TRAIN_MIX`` is below this
  module's 1.65, then to be confirmed on a second draw; the basic tasks are not touched). The
  ramp ending at a mix of 0.5 (``NOVEL_RAMP``): 3.69; the re-drawn higher weights at the scale
  the basic training left them (``NOVEL_REDRAW``): 2.73; noise of s.d. 0.1 on the slow
  potentials in the novel training only (``TRAIN_SLOW_NOISE``): 2.33; the new intention rows
  at s.d. 6 (``NOVEL_C0_STD``): 6.14; in the world [0, 0], [1, 0], [1, 0], [0, 0] of 5. None is
  adopted. With session 12's (a decaying rate 1.43 on this draw but 4.51 on another; s.d. 1
  3.86) and the earlier ones (rate 0.005: 3.96, 0.05: 2.96; the ramp over 0.8: 4.62; 15 000
  epochs: 1.41), no setting of the novel schedule we tried brings the loss near the 0.144 the
  same protocol reaches on known tasks 1 and 2.
* *A second seed* (seed 1, `book`, 2026-12-18, session 12; the same code, 620 CPU s): 4 / 9
  claims. The basic tasks succeed at 17 / 25 in the world (per task 4 / 3 / 3 / 5 / 2; the
  default world 12 / 25), below the claim's 0.8; the slow / fast timescale ratio 5.62; the
  novel tasks [0, 0], their training wandering (best loss 8.43 at mix 0.9; median of the
  last 500 epochs 16.4) and this seed's maps' ceiling for them only 3 / 5 and 2 / 5; the
  additional error 0.090 at ratio 2 against 0.121 at 14 (no rise); slow noise: count error
  2.46, 10 % of the runs with a primitive unfinished. Seed 0's 23 / 25 is not the rule.
* *The slow code is per run, not per primitive* (2026-12-18, session 11; ``slow_code_shares``,
  metric ``slow_code_release_shares``). At the onset of the release, which ends tasks 1-3
  alike, the basic network's slow activations (the taught runs at ``TRAIN_MIX``) lie 0.37 from
  their mean (RMS over the 15 runs, norm over the 20 units); the task explains 12 % of their
  variance, the object's position 38 %, and half differs from run to run. At the onset of the
  return home (all 25 runs): task 60 %, position 11 %, spread 0.41. Each of the 25
  demonstrations, with its own intention row, has its own slow trajectory; no primitive owns
  a region of slow space a new chain could call. Our basic set cannot ask for one: each of
  UD, LR, FB and the touch occurs in exactly one basic task, so a code by primitive and a code
  by task are the same thing here (only the reach, release and home are shared).
* *A basic set that calls each primitive from two contexts* (measured, not adopted). Tani
  2014 names the primitives and says only that task 5 involves no object (the clap); its
  chains are drawn in Fig. 9, which we do not have, so one primitive type per basic task (ours)
  is as consistent with the text as chains of two. Tried: 1 ``G UD×3 FB×2 R``, 2 ``G FB×3 LR×2
  R``, 3 ``G LR×3 R TL``, 4 ``G UD×2 R TL``, 5 ``CL×3`` (neither UD → LR nor a touch after FB;
  the tutor does all 25, T 205 instead of 145, basic training 1.4 × the CPU). The 8 × 8 map
  fitted to these steps cannot hold them: the coded replay's ceiling falls to 9 / 25 (per
  task 4 / 4 / 0 / 1 / 0; the clap's postures, 9 % of the steps instead of 12 %, decode with a
  mean worst-joint error of 0.034 against 0.022) and to [4, 1] for the novel tasks; the
  network reached a best loss of 0.157, 8 / 25 in the world (3 / 4 / 0 / 1 / 0), novel
  [0, 0] (loss 3.37). With the paper's map sizes the richer set costs the coding more than
  it could give the hierarchy.
* *Basic tasks that chain different primitives* (session 14, 2026-12-18; measured, not
  adopted). What Tani 2014, §III-C, fixes (our paraphrase): each basic task makes a different
  sequence of behaviour primitives (reaching, UD, LR, FB, each a stated number of times) from
  home back to home; the clap involves no object, and its task is the one without the object;
  the novel tasks recombine learned primitives. Which primitives a basic task chains, their
  order and counts are in its Fig. 9, not in the text. Our default set repeats one cyclic
  primitive per task, so the fast network never changes from one primitive to another except
  to and from the grasp, release and home. The alternative ``mt.CHAINED_SET`` (``G UD UD FB FB
  R``, ``G LR LR UD UD R``, ``G FB FB LR LR R``, ``CL CL CL``, ``TL TL CL CL``; no UD → LR, no touch
  after a release, no count of three; T 172 instead of 148). Screened without a network (the
  coded replay's ceiling, basic 25 + novel 5 + 5): with the maps at 300 epochs 21 + 3 + 2 (the
  failures mostly a touch read in the reach), at 1000 epochs 24 + 5 + 4 (today's set: 25 + 4 + 4
  at 300, 24 + 4 + 3 at 1000; at 300, ``CL CL TL TL`` for task 4: 15 + 4 + 1, the claps never
  read; every task chaining two, ``G LR LR FB FB R`` for task 4: 16 + 3 + 3; task 5 ``TL TL CL``:
  21 + 4 + 3), so the run used 1000. The rule, written before the run (adopt only if the
  basic tasks reach >= 0.8 in the world and the novel best loss is below today's 1.65 at the same
  novel settings; never by a claim count), on seed 0, `book` (650 CPU s): basic best loss 0.161,
  22 / 25 in the world (per task 4 / 5 / 4 / 5 / 4; default world 0.52), train RMSE 0.0118,
  timescale ratio 6.11 — but the novel best loss 4.40 (against 1.65), novel [0, 0] in the world
  and [0, 0] with the network's own predictions replayed (the maps' ceiling [5, 4]): not
  adopted. Claims 5 / 9 (the additional error at ratio 2 only 1.12 × that at 14, 0.117 against
  0.104; ratio 2 did 11 / 25 basic runs; slow noise count error 3.32, 8 % unfinished). In the world
  task 6 went ``G UD UD UD UD UD UD UD``, ``G``, nothing, ``G FB LR``, ``G FB FB FB R`` and task 7
  ``G FB FB UD UD UD``, ``G``, ``G``, ``G FB``, ``G FB FB R``: the higher network, re-drawn, no longer
  even counts to three (no basic task does). At the release onset the slow code is a little
  more by task (task share 29 %, position 25 %, spread 0.26; today's set 12 %, 38 %, 0.37).
  The control the rule asked for (today's set with the maps at 1000 epochs, the same seeds,
  286 CPU s): basic best loss 0.075, 24 / 25 in the world, but novel best loss 4.55 and [0, 0].
  So at equal maps the chained set's novel loss (4.40) is no better than today's set's (4.55);
  the jump from 1.65 comes with the maps' longer training, not with the chains: the novel
  phase's loss moves by a factor near 3 with a choice of the coding that leaves the basic
  tasks as good (24 / 25). And the chained set at today's exact settings (maps at 300 epochs,
  seed 0, book, 290 CPU s): basic best loss 0.166, 17 / 25 in the world (the maps' ceiling
  21), novel best loss 1.72 against 1.65, [0, 0]: neither criterion holds. At equal maps, then,
  chained against single primitives: 1.72 against 1.65 (300 epochs), 4.40 against 4.55 (1000).
  Chains of primitives in the basic set did not, on this seed, make the primitives easier to
  recombine for a re-drawn higher network. A second seed goes the other way (seed 1, the
  chained set at 300 map epochs, after the decision, not part of the rule): basic best loss
  0.153, 21 / 25 in the world, novel best loss 1.57, task 6 at 2 / 5 and task 7 at 0 / 5; today's
  set on seed 1 (session 12): 17 / 25 and 8.43, [0, 0]. Two seeds that disagree cannot decide
  between the sets; a comparison over several seeds at equal maps is what is missing.
* *Training noise on the slow units* (``TRAIN_SLOW_NOISE``; measured, not adopted). Noise of
  s.d. σ on the slow potentials at every step of the basic training (the novel training and
  acting without it), σ = 0 / 0.1 / 0.2, one network each (seed 0, book): basic best loss
  0.091 / 0.126 / 0.150 (measured without noise), 23 / 22 / 20 of 25 in the world; novel
  loss 1.65 / 1.00 / 1.17, in the world [1, 1] / [1, 0] / [1, 0] of 5. The slow code changes
  the way the failure above asks for: the slow weights grow (median Σ|w| per slow unit 17.8
  / 42.5 / 81.2), the slow potentials move faster when they move (99th percentile of |Δu|
  per step 0.081 / 0.155 / 0.305; of the activations' step 0.039 / 0.096 / 0.24) and sit
  still in between (median step 0.016 / 0.012 / 0.023), so the distances of the novel
  transitions shrink in steps — end of task 1's up–down to task 2's first left–right 31-49 /
  25-34 / 13-16 steps, task 3's release to task 5's touch 45-50 / 23-26 / 10-11 — and the
  release onsets of tasks 1-3 draw together (spread 0.37 / 0.056 / 0.16). In the world task
  6 goes straight from three up–downs to left–right at 2 / 2 / 5 of 5 positions; the σ = 0.2
  network then fails on what follows (a left–right short, no release). Task 7 still misses
  the touch after the release: a touch follows it at 2 / 0 / 2 positions, but only the
  σ = 0 network's one is right (the others: the right hand, or three touches). With the
  noise (σ = 0.2) in the novel training as well (``train_novel``'s ``slow_noise``): novel
  loss 1.41, [1, 0], up–down to left–right at 1 of 5. The basic tasks, the objective here,
  get worse with σ, so the option stays at 0. Last, σ = 0.05 through this module
  (``TRAIN_SLOW_NOISE``, its own noise seed; the runs above used a script's): basic loss
  0.150, 22 / 25; novel loss 1.26 and **task 6 at 4 / 5** in the world (the claim's 80 %;
  its predictions replayed 3 / 5), task 7 at 0 / 5 (no touch after the release at any
  position); slow weights × 1.3, novel jumps 23-34 and 34-37 steps, release spread 0.56.
  A second draw of the novel phase (its c0 and re-drawn higher weights from seed 100, the
  basic network kept): the σ = 0.05 network 0.98, task 6 at 3 / 5 (predictions 4 / 5; up–down
  to left–right at 5 / 5), task 7 0 / 5; the σ = 0 network 2.63, [1, 0]. One basic network
  per σ: whether the task-6 gain holds over basic seeds and how it depends on σ is not
  measured. Not adopted: the basic objective is worse, and picking σ on the novel result
  would select the claim's outcome.

Which weights are "the higher network's" (``HIGHER_TOP_DOWN``): Tani 2014, §III-C, lets only
the connectivity weights in the higher network change, not those of the lower and I/O
networks, and for Fig. 12 re-draws the weights only in the higher network; it does not list
the weights between the levels. We take the broad reading (both directions between slow and
fast, the slow biases, the new intention rows); the narrower ones reached higher losses (see
``HIGHER_TOP_DOWN`` and ``NOVEL_REDRAW``). Yamashita & Tani 2008's own text was not at hand.

Choices the paper leaves open are module constants marked "our choice".
"""

from __future__ import annotations

import numpy as np

from seqbook import config
from seqbook.analysis import timescales
from seqbook.experiments import OURS, Result
from seqbook.loop import FunctionAgent, SOMCoding, arm_targets, noise
from seqbook.loop import run as run_loop
from seqbook.nn import MTRNN, Adam, fit, init, next_step_batch
from seqbook.robots import humanoid as hum
from seqbook.robots.humanoid import HumanoidWorld
from seqbook.tasks import mtrnn_tasks as mt
from seqbook.tasks.positions import object_positions

DESCRIPTION = (
    "Chapter 10: an MTRNN with Kohonen-coded vision and proprioception learns five primitive "
    "chains on the humanoid, composes two novel ones by retraining only its slow units, and the "
    "τ ratio decides whether it can (Tani 2014, §III-C; Yamashita & Tani 2008)"
)
_TANI14 = "Tani 2014"

#: Kohonen maps (paper: 6×6 vision, 8×8 proprioception, σ ≈ 0.01 in the paper's scaling)
VISION_MAP, PROPRIO_MAP = (6, 6), (8, 8)
#: softmax temperatures of the vision and proprioception codes: our choice, for our [0, 1]
#: joints (the paper's σ ≈ 0.01 blurs our maps: decoding then mixes neighbouring postures)
SIGMA = (0.001, 0.001)
#: the maps are fitted to the demonstrated steps only, not to the final postures held to pad
#: every demonstration to a common length (our choice). Measured (seed 0, book data, task 2 =
#: LR × 3): the taught joints, coded and decoded, replayed as joint targets in the world (what
#: a network predicting the codes perfectly would do), succeed in 20 / 25 basic runs (task 5:
#: 1 / 5) and 4 / 5 and 1 / 5 of novel tasks 6 and 7 with maps fitted to the padded batch (the
#: held postures are 34 % of its steps, most of them home), in 22 / 25 (task 5: 5 / 5; tasks
#: 1-3: 4 / 5 each) and 4 / 5 and 3 / 5 with maps fitted to the demonstrated steps
MAP_DEMONSTRATED_ONLY = True
#: the map training (batch map, width 4 → 0.1 cells, rate 0.5 → 0.02, 300 epochs) and the
#: proprioceptive σ 0.001: our choice, measured as the ceiling above (coded, decoded, replayed in
#: the world; basic 25 runs + novel 5 + 5): width 4 → 0.15 with σ (0.001, 0.003) (before):
#: 22 + 4 + 3; → 0.15, σ_p 0.001: 22 + 4 + 4; → 0.1: 25 + 4 + 3 (σ_p 0.003), 25 + 4 + 4
#: (σ_p 0.001, used); → 0.05: 25 + 4 + 3 / 24 + 4 + 4; → 0.3 or 0.5: 14-16 + 3 + 1-2; σ_p
#: 0.005 or 0.01 (→ 0.15): 14 + 3 + 2; σ_v 0.0005-0.002 changes nothing; 600 or 1000 epochs
#: 21-24. Task 6 failed at position 0 in every map whose runs we read (a touch read in the reach).
#: Trained on these maps the basic network (seed 0, 5000 epochs) reached 23 / 25 in the world
#: (best loss 0.091; the sparser code's KL is not comparable with the 0.074 before, where it
#: reached 21 / 25). 1000 epochs (session 14, seed 0, book; a control of the chained basic set,
#: module docstring): ceiling 24 + 4 + 3, the basic network 24 / 25 (best loss 0.075), but the
#: novel best loss 4.55 against 1.65 at 300, no novel run: 300 stays
SOM_EPOCHS, SOM_WIDTH = 300, (4.0, 0.1)
#: unit counts: slow 20 (2 of them intention units), fast 30 (the text; Fig. 10 shows 60)
N_SLOW, N_FAST, N_INTENTION = 20, 30, 2
#: time constants (paper): I/O 2, fast 5, slow 70
TAU_IO, TAU_FAST, TAU_SLOW = 2.0, 5.0, 70.0
#: Adam step size and gradient-norm clip: our choice (the paper uses plain gradient descent).
#: Measured (seed 0, the book run of 1500 epochs, one BLAS thread, with the 5 mm object jitter
#: then used, see ``OBJECT_SIGMA``): at this constant rate the basic loss
#: spikes twice (to 3.5 from 0.71 at epoch 620, to 1.35 from 0.42 at 1071) and recovers, ending
#: at 0.215 after 1500 epochs (12 / 25 tasks); a longer run spiked to 4.1 from 0.25 at epoch
#: 2414, and at `paper` scale the loss climbed from 0.08 at epoch 4200 to 0.71 at 5000. Adam's
#: step is about the rate per weight whatever the gradient's size, so the norm clip cannot stop
#: a spike. A rate decaying exponentially to 0.001 over the run removes the spikes but trains
#: less: over 3000 epochs the loss fell smoothly to 0.19 with 9 / 25 tasks; the whole book run
#: with it (1500 epochs) gave 3 / 25 tasks and a slow / fast timescale ratio of 1.65. So it is
#: not used; the constant rate is kept and its spikes are answered by ``KEEP_BEST``
LR, CLIP = 0.02, 1.0
#: keep the best parameters (our choice): every training (basic, novel, every network of the
#: sweep, every seed) ends with the parameters of its lowest training loss, the final ones
#: included — the loss is the whole-batch KL that Adam descends, so this is the usual
#: checkpoint of the best epoch, not a selection on the world's judgement. Measured without it
#: (seed 0, book, 3000 epochs): the ratio-2 network of the sweep ended on a spike (its loss
#: 0.165 at epoch 2951, 1.13 at the last), which failed ``sweep_basic_flat`` by itself
KEEP_BEST = True
#: s.d. of Gaussian noise added to the slow units' potentials at every step of the *basic*
#: training (our choice; the paper does not mention training noise): 0, none. The noise is
#: additive, so the hand-written BPTT stays the exact gradient of the noisy forward pass; a
#: fresh draw at every step and epoch; the kept-best loss (``KEEP_BEST``) is then the noisy one.
#: Measured (seed 0, book, 5000 epochs, one network each; the module docstring): see
#: "Training noise on the slow units" there. Not adopted. In the novel training only (the basic
#: network without noise; ``train_novel``'s ``slow_noise``, s.d. 0.1; session 13, the module's
#: draw): novel best loss 2.33 against 1.65, in the world [1, 0]: not adopted either
TRAIN_SLOW_NOISE = 0.0
#: basic-training epochs at `book` scale: the paper's 5000. Measured (seed 0, book data, one
#: run to 5000 epochs, each checkpoint's parameters acted in the world): with the kept best
#: parameters (``KEEP_BEST``) 19, 19, 20, 21, 21 and 22 / 25 tasks after 2500, 3000, 3500,
#: 4000, 4500 and 5000 epochs; with the final parameters 19, 19, 20, 16, 19 and 21 (at epoch
#: 4000 the run sat on a spike, loss 0.21 against its best 0.076). 5000 epochs cost 209 CPU s
#: (one thread). An earlier measurement without keep-best: 7 / 25 after 1000 epochs, 11 after
#: 1500 and 2000 (the clap task: 0 / 5 until 2000). Fewer epochs leave the fast clap (hands
#: 6 cm apart at best, 4.5 cm needed) and the grasp's approach too smooth
BOOK_EPOCHS = 5000
#: share of the network's own prediction in its input during training (our choice, after the
#: MTRNN literature's 0.9 : 0.1 mix of own prediction and target). We measured the alternatives
#: at 1000-1500 epochs: fed the demonstration (0) or half of it (0.5), the network follows the
#: sensed object position and ignores its intention; at 0.9 the intentions differ
TRAIN_MIX = 0.9
#: share of the network's own prediction in its input while it acts in the world (our choice:
#: the same as in training)
ACT_MIX = TRAIN_MIX
#: standard deviation of the random initial intentions c0 (our choice: distinct starting
#: intentions break the symmetry between the sequences; the paper does not say how c0 starts)
C0_STD = 3.0
#: float32 arithmetic for training and acting (our choice: about 1.6 × faster than float64)
DTYPE = np.float32
#: the world (our choice): a grasp tolerates a 15 mm gap between hand and box, a clap 15 mm
#: between the hands, a touch 10 mm (the default world's 5-6 mm are finer than the 8 × 8
#: proprioceptive code places the hands; the paper's robot had compliant hands); the hold lets
#: go beyond 30 mm. ``task_success_default_world`` reports the same runs in the default world.
WORLD = hum.WorldParams(grasp_tol=0.015, release_tol=0.03, clap_tol=0.015, touch_tol=0.01)
#: jitter [m] of the object around its named position in the demonstrations: none (our
#: choice; the tutor's default is 5 mm). Measured (seed 0, book data, 1500 epochs): with the
#: 5 mm jitter every one of the 25 demonstrations starts from its own sight of the object (head
#: angles up to 0.033 from those at the named position, scaled), and the network keys its
#: sequence on that first sight instead of on its intention. Run from the named position with
#: its own prediction fed back entirely (the world read only at the first step), its units
#: left those of the same network run on the taught first input by up to 0.9 within 20 steps,
#: and most failed runs in the world did another task's primitives (12 / 25 succeeded; the
#: network's own prediction, replayed as joint targets, succeeded 18 / 25). Without the jitter
#: the five tasks at a position begin with the same sight, only the intention tells them apart
#: (as the paper intends), and every intention is tested where it was taught. Its effect on
#: the score is small (seed 0, 3000 epochs): with the jitter 18 / 25 runs succeeded in the world
#: and 24 / 25 of the network's own predictions, replayed; without it 19 / 25 and 21 / 25 (the
#: runs lost in the closed loop fall from 6 to 2, the predictions are a little less precise)
OBJECT_SIGMA = 0.0
#: steps the final posture is held after each demonstration (the robot must stay at home)
HOLD = 10
#: the τ ratios of Fig. 12 (τ_f = 5)
RATIOS = (1.0, 2.0, 5.0, 10.0, 14.0)
#: what the novel-task training may change, "the higher network" (our reading of Tani 2014,
#: §III-C, where only the higher network's weights change and those of the lower and I/O
#: networks stay fixed; the paper does not list them): every weight that touches a slow unit —
#: slow → slow, fast → slow and the top-down slow → fast — and the slow biases, with the two
#: new intention rows (c0 of the 2 intention units, Eq. 8). The lower and I/O networks — fast →
#: fast, fast ↔ I/O, vision ↔ vision, proprio ↔ proprio, the input weights, the fast and I/O
#: biases — and the old intention rows stay frozen (``frozen_max_change``). The weights are
#: split by the units they touch: a weight belongs to the lower and I/O networks when both its
#: ends do. The other reading (only the weights *into* slow units; ``top_down=False``) leaves
#: the higher network no weight of its own through which to act. See ``_sizes`` for what each
#: reading measured
HIGHER_TOP_DOWN = True
#: the novel-task training schedule (our choice; the paper: the higher network retrained for
#: 5000 epochs): the share of the network's own prediction in the input rises from 0 (teacher
#: forcing) to ``TRAIN_MIX`` in ``NOVEL_RAMP_STEPS`` equal steps over the first ``NOVEL_RAMP``
#: of the epochs, then stays at ``TRAIN_MIX`` (:func:`train_novel`). Trained at ``TRAIN_MIX``
#: from the start, the novel loss stays near that of an untrained network (see ``_sizes``).
#: The module's run (seed 0, `book`, the basic network of best loss 0.091): the loss at the end
#: of the ramp's steps 0.82 (mix 0), 0.58 (0.45), 0.68 (0.54), 1.37 (0.72), 2.57 (0.81), then
#: at 0.9 a median of 4.1 over the first 250 epochs, 2.0-2.4 over the last 750, best 1.65.
#: Measured on 2026-12-18 (session 13, the same basic network and draw), the ramp ending at a
#: mix of 0.5 (its last phase and kept best at 0.5, the loss then measured at ``TRAIN_MIX``):
#: 0.495 at 0.5 but 3.69 at 0.9 against 1.65 (in the world [0, 0] of 5): not adopted
NOVEL_RAMP, NOVEL_RAMP_STEPS = 0.5, 10
#: Adam's step size at the end of the novel training's final phase (at ``TRAIN_MIX``, after the
#: ramp): it falls geometrically from ``LR`` at the phase's first epoch to this at its last (our
#: choice; the paper uses plain gradient descent and states no schedule). ``LR``: constant.
#: Measured on 2026-12-18 (seed 0, `book`, the basic network of best loss 0.091), because the
#: final phase at the constant rate wanders (losses 1.4-4.7 at mix 0.9 between epochs 2500 and
#: 5000 in one run; its best at epoch 4987): falling to 0.002, the novel best loss 1.43 against
#: 1.65 (decoded RMSE 0.039 against 0.048) on the module's draw of the novel phase, but 4.51
#: against 2.63 on a second draw (its c0 and re-drawn higher weights from seed 100), and the
#: ratio-2 network of the sweep's additional RMSE 0.086 against 0.067. The loss does not say
#: the decay helps: not adopted. (In the world: [0, 0], [0, 0] and [0, 0] against [1, 1],
#: [1, 0] and [0, 0] of 5; the whole `book` run with it 545 CPU s, the same 6 / 9 claims)
NOVEL_LR_FINAL = LR
#: re-draw the higher network before the novel training (``randomize_slow``): yes, as in the
#: paper's Fig. 12 protocol (for the main experiment, Fig. 11, the text says only that the
#: higher network's weights alone were retrained; one choice for every network here). The
#: alternative, measured (seed 0, book, 5000 novel epochs, ``NOVEL_RAMP``; best loss at mix
#: 0.9; tasks 6 / 7 succeeding in the world out of 5 positions each) — on the maps of before
#: (``SOM_WIDTH`` → 0.15, σ_p 0.003; basic network: best loss 0.074, 21 / 25): re-drawn,
#: random c0: 0.546, 1 / 0; re-drawn at a 4 × smaller rate (0.005): 0.728, 2 / 0; kept, c0
#: ``"recognised"``: 0.382, 3 / 0; kept, c0 copied from task 1's (task 6) and task 3's (task
#: 7) intention at the same position, the task labels read (a check only): 0.371, 3 / 0. On
#: the present maps (basic network: 0.091, 23 / 25): re-drawn, random c0 (this module): 1.65,
#: 1 / 1 — the first task-7 run of ours to touch the box after its release; kept, c0
#: ``"recognised"``: 0 / 0 (the whole `book` run with it: 6 / 9 claims, the ratio-2 network
#: 0 / 0 too). Five positions per task cannot tell these apart; the paper's protocol is kept.
#: Also on the present maps, re-drawn: at a 4 × smaller rate (0.005) 3.96, 0 / 0; at 2.5 ×
#: the rate (0.05) 2.96, 0 / 0 (its last loss 12.6); the ramp over 0.8 of the epochs instead of
#: 0.5: 4.62, 0 / 0; kept, random c0: 4.37, 0 / 0 (its last loss 21.3). Diagnostic upper bound, not a result: the
#: *whole* network trained on tasks 6 and 7 alone (every weight free, kept, random c0): on the
#: maps of before, at ``LR``, best 0.164, 0 / 0 (its loss spiked to 30.8 at the last epoch);
#: on the present maps at 0.005, best 0.079 (the basic network's 0.091), 2 / 2. So the frozen
#: lower network costs the novel training a loss 20 × higher (1.65 against 0.079), and even
#: the unconstrained network reproduces the novel chains in the world at only 2 of 5
#: positions after 5000 epochs (a cycle short or a touch too many). Measured on 2026-12-18 (the
#: present maps): only the incoming slow weights re-drawn, the top-down ones kept from the basic
#: training and trained: 1.80, 2 / 0; kept, at 0.005: 3.25, 0 / 0 (at 0.02: 4.37 above). Why
#: the re-drawn network still fails: the module docstring (the frozen lower network). Measured
#: on 2026-12-18 (session 13, the module's draw): the re-drawn blocks (slow ← slow, slow ← fast,
#: slow → fast) rescaled to the s.d. the basic training left in each (0.44, 0.43, 0.81, against
#: the draw's 1 / sqrt(N) = 0.082; the novel training takes them to 1.5, 2.9 and 1.6): best loss
#: 2.73 against 1.65, in the world [1, 0]: not adopted
NOVEL_REDRAW = True
#: how the new intention rows (c0 of the 2 intention units) of the novel demonstrations start
#: (our choice; the paper does not say): ``"random"`` — drawn N(0, ``C0_STD``) as for the basic
#: tasks; ``"recognised"`` — each at the learned basic intention that predicts that novel
#: demonstration best (the lowest training loss at ``TRAIN_MIX`` over the whole demonstration,
#: among the 25 basic rows; :func:`recognised_intentions`): recognition by choice among known
#: intentions, the task labels never read (at seed 0 it picks a task-1 row for every task-6
#: demonstration and a task-3 row for every task-7 one, the basic tasks that open the same
#: way). Only meaningful with the higher network kept (``NOVEL_REDRAW = False``)
NOVEL_C0 = "random"
#: s.d. of the two new intention rows' random start (``NOVEL_C0`` ``"random"``; our choice, the
#: paper does not say): ``C0_STD``, as for the basic rows. Measured on 2026-12-18 (seed 0,
#: `book`, the basic network of best loss 0.091, the module's draw of the novel phase): s.d. 1
#: (initial slow potentials nearer the sigmoid's middle) gave the novel best loss 3.86 against
#: 1.65 at 3 (in the world [0, 0] against [1, 1] of 5): not adopted. Session 13 (the same
#: draw): s.d. 6, about the spread the basic training leaves in the 25 basic rows (s.d. 5.8),
#: 6.14 (last 500 epochs' median 19.9; [0, 0]): not adopted
NOVEL_C0_STD = C0_STD
#: noise on the slow units' potentials in the perturbation test (our choice of size; the paper
#: says only that the slow units were perturbed slightly). Measured on 2026-12-18 (book seed
#: 0, the basic network, the 50 runs of the test, the same noise seed): s.d. 0, 0.1, 0.25,
#: 0.5 give a mean count error of 0.04, 0.50, 1.46, 2.54 with 4, 2, 2, 2 % of the runs leaving
#: a primitive unfinished (success 0.92, 0.62, 0.14, 0.04). The claim holds below about 0.25
#: and fails at this size; the size was fixed before this curve was measured and is kept (a
#: size picked after seeing the curve would select the claim's outcome)
SLOW_NOISE = 0.5

#: the metric keys of :func:`run`
METRICS: tuple[str, ...] = (
    "train_rmse",
    "task_success",
    "task_success_per_task",
    "task_success_default_world",
    "slow_fast_timescale_ratio",
    "tau_slow_measured",
    "tau_fast_measured",
    "novel_task_success",
    "novel_coded_replay_success",
    "novel_prediction_replay_success",
    "slow_code_release_shares",
    "novel_train_rmse",
    "basic_train_loss",
    "novel_train_loss",
    "frozen_max_change",
    "ratio_sweep",
    "perturbed_slow_count_error",
    "perturbed_slow_aborted",
    "perturbed_slow_success",
    "n_epochs",
    "n_novel_epochs",
    "n_fast",
)
#: the claim ids of :func:`run`, in table order
CLAIMS: tuple[str, ...] = (
    "train_rmse",
    "task_success",
    "slow_is_slower",
    "novel_tasks",
    "frozen_unchanged",
    "sweep_basic_flat",
    "sweep_additional_rises",
    "sweep_novel_fail_small_ratio",
    "slow_noise_counts",
)


# ---------------------------------------------------------------------------------------------
# data
# ---------------------------------------------------------------------------------------------
def task_data(tasks, *, seed: int, positions=None, repeats: int = 1, T: int | None = None):
    """Demonstrations of ``tasks`` at the layout's positions, each held at its final posture
    until a common length.

    Returns
    -------
    dict
        ``sense`` (B, T, 10), ``task`` (B,), ``position`` (B,) index into the layout,
        ``object_xy`` (B, 2) nominal positions, ``lengths`` (B,) the tutor's lengths, ``labels``
        (B, T) primitive symbols (analysis only; ``""`` after the end), ``T``.
    """
    names, xy = object_positions(mt.LAYOUT, positions)
    rng = config.rng(seed)
    demos = [
        mt.demonstrations(
            k, rng, positions=names, repeats=repeats, world_params=WORLD, object_sigma=OBJECT_SIGMA
        )
        for k in tasks
    ]
    T = int(max(d.lengths.max() for d in demos) + HOLD) if T is None else int(T)
    B = sum(d.sense.shape[0] for d in demos)
    sense = np.empty((B, T, 10))
    labels = np.full((B, T), "", dtype=object)
    lengths, task, pos = [], [], []
    row = 0
    for k, d in zip(tasks, demos):
        sym = np.array(mt.primitive_symbols(d.label_names), dtype=object)
        for b, L in enumerate(d.lengths):
            L = min(int(L), T)
            sense[row, :L] = d.sense[b, :L]
            sense[row, L:] = d.sense[b, L - 1]
            labels[row, :L] = sym[d.labels[b, :L]]
            lengths.append(L)
            task.append(k)
            pos.append(b // repeats)
            row += 1
    return {
        "sense": sense,
        "task": np.array(task),
        "position": np.array(pos),
        "object_xy": xy[np.array(pos)],
        "lengths": np.array(lengths),
        "labels": labels,
        "T": T,
    }


def make_coding(sense, *, seed: int, lengths=None) -> SOMCoding:
    """The two Kohonen maps trained on ``sense`` and frozen (6×6 vision, 8×8 proprioception);
    with ``lengths`` (B,) only on the first ``lengths[b]`` steps of each row, the demonstrated
    ones (``MAP_DEMONSTRATED_ONLY``)."""
    if lengths is not None:
        S = np.asarray(sense)
        sense = np.concatenate([S[b, : int(L)] for b, L in enumerate(lengths)])
    with config.one_blas_thread():
        return SOMCoding.fit(
            sense,
            rng=config.rng(seed),
            n_epochs=SOM_EPOCHS,
            shapes=(VISION_MAP, PROPRIO_MAP),
            width=SOM_WIDTH,
            sigma=SIGMA,
        )


def make_network(coding: SOMCoding, n_seq: int, *, ratio: float = TAU_SLOW / TAU_FAST,
                 n_fast: int = N_FAST, seed: int = 0) -> MTRNN:  # fmt: skip
    """The paper's MTRNN: I/O groups of the codes (τ 2), ``n_fast`` fast (τ 5) and 20 slow
    (τ = ratio · 5) context units, 2 slow intention units with a learned initial state per
    sequence, the level connectivity (slow and I/O not connected, vision and proprio apart)."""
    net = MTRNN(
        coding.out_groups,
        n_fast=n_fast,
        n_slow=N_SLOW,
        tau_io=TAU_IO,
        tau_fast=TAU_FAST,
        tau_slow=ratio * TAU_FAST,
        n_seq=n_seq,
        dtype=DTYPE,
        rng=config.rng(seed),
    )
    rng = config.rng(seed + 1)
    net.params["c0"][:] = rng.normal(0.0, C0_STD, net.params["c0"].shape)
    return net


def _batch(coding: SOMCoding, sense, index):
    return next_step_batch(coding.encode(sense), index=np.asarray(index))


class _BestParams:
    """``fit`` callback that remembers the parameters of the lowest training loss seen.

    ``fit`` records at epoch ``e`` the loss of the parameters *before* update ``e``, and calls
    back after it, so the parameters that loss belongs to are those copied at the previous call.
    """

    def __init__(self, net):
        self.net = net
        self.prev = net.copy_params()
        self.loss, self.params, self.epoch = np.inf, None, -1

    def __call__(self, epoch: int, loss: float) -> None:
        if loss < self.loss:
            self.loss, self.params, self.epoch = float(loss), self.prev, int(epoch)
        self.prev = self.net.copy_params()


class _SlowNoise:
    """While active, each step of ``net``'s time loop (the training's forward pass) adds
    ``sd`` · N(0, 1) to the slow units' potentials before their activation
    (``TRAIN_SLOW_NOISE``), through the engine's public ``potential_hook``
    (:meth:`seqbook.nn.MTRNN.potential_hook_set`): the cache the backward pass reads holds the
    noisy potentials, so the BPTT gradient is that of the noisy forward pass. The step-by-step
    API (acting in the world) is left alone; ``sd`` 0 sets no hook.
    """

    def __init__(self, net, sd: float, rng: np.random.Generator):
        self.net, self.sd, self.rng = net, float(sd), rng
        self.slow = net.groups()["slow"]
        self._set = None

    def _add(self, t: int, u: np.ndarray) -> None:
        u[:, self.slow] += (
            self.sd * self.rng.standard_normal((u.shape[0], len(self.slow)))
        ).astype(u.dtype)

    def __enter__(self):
        self._set = self.net.potential_hook_set(self._add if self.sd > 0 else None)
        self._set.__enter__()
        return self

    def __exit__(self, *exc):
        return self._set.__exit__(*exc)


def train(net, coding, sense, epochs: int, *, index=None, trainable=None, progress=False,
          desc="training", keep_best: bool = KEEP_BEST, lr: float = LR, slow_noise: float = 0.0,
          noise_seed: int = 0) -> np.ndarray:  # fmt: skip
    """Train ``net`` on the codes of ``sense`` (KL per softmax group; Adam, clipped); with
    ``keep_best`` (default ``KEEP_BEST``) ``net`` ends with the parameters of the lowest
    training loss of the run (the final parameters' loss included), see ``KEEP_BEST``. With
    ``slow_noise`` > 0, noise of that s.d. on the slow potentials at every training step
    (``TRAIN_SLOW_NOISE``; drawn from ``noise_seed``); the final loss is measured without it.

    Under one BLAS thread (:func:`seqbook.config.one_blas_thread`): float32 training amplifies
    the last bit of a product, and a multi-threaded BLAS sums in an order that depends on its
    thread count, so without it one seed trains different networks on different machines.

    Returns the loss history (before each update; with ``keep_best`` one more entry, the loss of
    the final parameters).
    """
    index = np.arange(len(sense)) if index is None else np.asarray(index)
    batch = _batch(coding, sense, index)
    kw = {"mix": TRAIN_MIX}
    best = _BestParams(net) if keep_best else None
    noisy = _SlowNoise(net, slow_noise, config.rng(noise_seed))
    with config.one_blas_thread():
        with noisy:
            hist = fit(
                net,
                batch,
                Adam(lr, clip=CLIP),
                epochs,
                loss_kwargs=kw,
                trainable=trainable,
                callback=best,
                progress=progress,
                desc=desc,
            )
        if best is None:
            return hist
        final = float(net.loss(batch, **kw))
    if best.params is not None and best.loss < final:
        for k, v in best.params.items():
            net.params[k][...] = v
    return np.append(hist, final)


def train_novel(net, coding, sense, epochs: int, *, index, trainable, progress=False,
                desc="novel training", lr: float = LR, ramp: float | None = None,
                ramp_steps: int | None = None, keep_best: bool = KEEP_BEST,
                slow_noise: float = 0.0, noise_seed: int = 0,
                lr_final: float | None = None) -> np.ndarray:  # fmt: skip
    """The novel-task training (``NOVEL_RAMP``): the share of the network's own prediction in
    its input rises from 0 (the demonstration fed in, teacher forcing) to ``TRAIN_MIX`` in
    ``ramp_steps`` equal steps over the first ``ramp`` of the ``epochs``, then stays at
    ``TRAIN_MIX``; one Adam throughout (its moments carried from step to step). With
    ``keep_best``, ``net`` ends with the parameters of the lowest loss of the final phase (at
    ``TRAIN_MIX``; losses at different mixes do not compare), the final ones included.

    ``slow_noise``: as for :func:`train` (noise on the slow potentials while training; the
    final loss without it). ``lr_final`` (default ``NOVEL_LR_FINAL``): the step size falls
    geometrically from ``lr`` to it over the final phase (equal to ``lr``: constant).

    Returns the loss history (each entry at its phase's mix; with ``keep_best`` one more entry,
    the loss of the final parameters at ``TRAIN_MIX``).
    """
    ramp = NOVEL_RAMP if ramp is None else float(ramp)
    ramp_steps = NOVEL_RAMP_STEPS if ramp_steps is None else int(ramp_steps)
    lr_final = NOVEL_LR_FINAL if lr_final is None else float(lr_final)
    if not lr_final > 0:
        raise ValueError(f"lr_final must be > 0, got {lr_final!r}")
    if not 0.0 <= ramp < 1.0:
        raise ValueError(f"ramp must be a share of the epochs in [0, 1), got {ramp!r}")
    if ramp_steps < 1:
        raise ValueError(f"ramp_steps must be a positive integer, got {ramp_steps!r}")
    index = np.asarray(index)
    batch = _batch(coding, sense, index)
    n_ramp = int(round(ramp * epochs)) // ramp_steps if ramp > 0 else 0
    phases = [(TRAIN_MIX * i / ramp_steps, n_ramp) for i in range(ramp_steps) if n_ramp]
    phases.append((TRAIN_MIX, int(epochs) - n_ramp * len(phases)))
    opt = Adam(lr, clip=CLIP)
    hists, best = [], None
    noisy = _SlowNoise(net, slow_noise, config.rng(noise_seed))
    with config.one_blas_thread():
        for i, (mix, n) in enumerate(phases):
            last = i == len(phases) - 1
            best = _BestParams(net) if (keep_best and last) else None
            callback = best
            if last and lr_final != lr and n > 1:
                callback = _Decay(opt, lr, lr_final, n, best)
            with noisy:
                hists.append(
                    fit(
                        net,
                        batch,
                        opt,
                        n,
                        loss_kwargs={"mix": mix},
                        trainable=trainable,
                        callback=callback,
                        progress=progress,
                        desc=f"{desc}, mix {mix:.2f}",
                    )  # fmt: skip
                )
        hist = np.concatenate(hists)
        if best is None:
            return hist
        final = float(net.loss(batch, mix=TRAIN_MIX))
    if best.params is not None and best.loss < final:
        for k, v in best.params.items():
            net.params[k][...] = v
    return np.append(hist, final)


class _Decay:
    """``fit`` callback: after epoch ``e`` of ``n`` the optimiser's step size is
    ``lr0 · (lr1 / lr0) ** ((e + 1) / (n - 1))`` (``lr0`` at the first update, ``lr1`` at the
    last), then ``then`` (a callback or None) is called."""

    def __init__(self, opt, lr0: float, lr1: float, n: int, then=None):
        self.opt, self.lr0, self.ratio, self.n, self.then = opt, float(lr0), lr1 / lr0, int(n), then
        opt.lr = self.lr0

    def __call__(self, epoch: int, loss: float) -> None:
        self.opt.lr = self.lr0 * self.ratio ** (min(epoch + 1, self.n - 1) / (self.n - 1))
        if self.then is not None:
            self.then(epoch, loss)


def training_loss(net, coding, sense, index) -> float:
    """The training loss (KL at ``TRAIN_MIX``) of ``net``'s present parameters on ``sense``."""
    with config.one_blas_thread():
        return float(net.loss(_batch(coding, sense, index), mix=TRAIN_MIX))


def decoded_rmse(net, coding, sense, index) -> float:
    """RMS error of the decoded one-step predictions against the scaled sensations."""
    X = coding.encode(sense)
    with config.one_blas_thread():
        y = net.forward(X[:, :-1], index=np.asarray(index), mix=TRAIN_MIX)["y"]
    return float(np.sqrt(np.mean((coding.decode(y) - sense[:, 1:]) ** 2)))


def slow_trainable(net: MTRNN, new_rows, *, top_down: bool | None = None) -> dict:
    """What the novel-task training may change (``HIGHER``): the higher network's weights —
    every weight that ends at a slow unit (slow → slow, fast → slow), with ``top_down`` (default
    ``HIGHER_TOP_DOWN``) also those that start at one (slow → fast) — the slow biases, and the
    intention rows ``new_rows``."""
    top_down = HIGHER_TOP_DOWN if top_down is None else bool(top_down)
    g = net.groups()
    W = np.zeros(net.params["W"].shape, bool)
    W[g["slow"], :] = True
    if top_down:
        W[:, g["slow"]] = True
    W &= net.W_mask.astype(bool)
    b = np.zeros(net.N, bool)
    b[g["slow"]] = True
    c0 = np.zeros(net.params["c0"].shape, bool)
    c0[np.asarray(new_rows)] = True
    return {"W": W, "b": b, "c0": c0}


def recognised_intentions(net: MTRNN, coding: SOMCoding, sense, candidates) -> np.ndarray:
    """For each demonstration in ``sense`` (B, T, 10), the row of ``candidates`` (indices into
    ``net.params["c0"]``) whose intention predicts it best: the lowest training loss (KL at
    ``TRAIN_MIX``) of that demonstration started from that row's c0 (``NOVEL_C0``)."""
    S = np.asarray(sense)
    cand = np.asarray(candidates, dtype=int)
    losses = [[training_loss(net, coding, S[i : i + 1], [r]) for r in cand] for i in range(len(S))]
    return cand[np.argmin(np.asarray(losses).reshape(len(S), len(cand)), axis=1)]


def randomize_slow(net: MTRNN, *, seed: int, top_down: bool | None = None) -> None:
    """New random weights (and zero biases) of the higher network, drawn as at initialisation
    (std ``1 / sqrt(N)``): its incoming weights, with ``top_down`` (default
    ``HIGHER_TOP_DOWN``) also its slow → fast weights. Fig. 12's additional training starts
    from them (and so does ours, at every ratio)."""
    top_down = HIGHER_TOP_DOWN if top_down is None else bool(top_down)
    g = net.groups()
    slow, fast = g["slow"], g["fast"]
    rng = config.rng(seed)
    fresh = init.normal((len(slow), net.N), 1.0 / np.sqrt(net.N), rng, net.dtype)
    net.params["W"][slow, :] = fresh * net.W_mask[slow, :]
    net.params["b"][slow] = 0.0
    if top_down:
        down = init.normal((len(fast), len(slow)), 1.0 / np.sqrt(net.N), rng, net.dtype)
        net.params["W"][np.ix_(fast, slow)] = down * net.W_mask[np.ix_(fast, slow)]


# ---------------------------------------------------------------------------------------------
# acting in the world
# ---------------------------------------------------------------------------------------------
def act(net, coding, data, index, *, T: int | None = None, hooks=(), record_states=True,
        world_params=None):  # fmt: skip
    """Run the network in the humanoid world from intentions ``index`` at the rows' object
    positions (``world_params``: default ``WORLD``); returns the episode."""
    T = int(data["T"] - 1 if T is None else T)
    params = WORLD if world_params is None else world_params
    world = HumanoidWorld(len(index), object_xy=data["object_xy"], params=params)
    agent = coding.agent(net, index=np.asarray(index), record_states=record_states, mix=ACT_MIX)
    with config.one_blas_thread():  # closed loop in float32: the same summation order as training
        return run_loop(agent, world, T, hooks=hooks)


def _restored(net, params: dict, n_seq: int):
    """A copy of ``net`` with ``params`` (the network as the basic training left it)."""
    base = net.copy()
    for k, v in params.items():
        base.params[k] = v.copy()
    base.n_seq = n_seq
    return base


def judge_episode(ep, tasks) -> dict:
    """Judge every robot of ``ep`` against its task (``tasks`` (B,)); world record only."""
    tasks = np.asarray(tasks)
    B = len(tasks)
    success = np.zeros(B, bool)
    count_error = np.zeros(B, int)
    aborted = np.zeros(B, int)
    symbols = [None] * B
    for k in np.unique(tasks):
        rows = np.flatnonzero(tasks == k)
        j = mt.judge(
            int(k),
            obj_pos=ep.world["obj_pos"][rows],
            events={e: v[rows] for e, v in ep.events.items()},
            held=ep.events["held"][rows],
            sense=ep.sensation[rows],
            hands=ep.world["hands"][rows],
        )
        success[rows] = j["success"]
        count_error[rows] = j["count_error"]
        aborted[rows] = j["aborted"]
        for r, s in zip(rows, j["symbols"]):
            symbols[r] = s
    return {"success": success, "count_error": count_error, "aborted": aborted,
            "symbols": symbols}  # fmt: skip


def replay_plan(plan, object_xy, tasks, *, world_params=None) -> dict:
    """Replay ``plan`` (B, T, 10), a sensation per step, as the arm's joint targets in the world
    (no network: target ``t`` is ``plan[:, t, 2:]``, held at the last step) with the box at
    ``object_xy`` (B, 2); judge every run against ``tasks`` (B,) (:func:`judge_episode`).

    The controls of chapter 10: the taught joints through the maps (what a network predicting
    the codes perfectly would do) and the network's own one-step predictions
    (:func:`own_predictions`)."""
    plan = np.asarray(plan, dtype=float)
    clock = {"t": 0}

    def targets(world):
        clock["t"] += 1
        return arm_targets(plan[:, min(clock["t"], plan.shape[1] - 1), 2:])

    params = WORLD if world_params is None else world_params
    world = HumanoidWorld(len(plan), object_xy=np.asarray(object_xy), params=params)
    ep = run_loop(FunctionAgent(targets, reads="world"), world, plan.shape[1] - 1)
    return judge_episode(ep, tasks)


def own_predictions(net, coding, sense, index) -> np.ndarray:
    """The network's one-step predictions on the taught runs ``sense`` (B, T, 10) from
    intentions ``index``, its input mixed as in training (``TRAIN_MIX`` of its own previous
    prediction), decoded: ``own[:, t]`` predicts ``sense[:, t]`` (``own[:, 0]`` is the taught
    first step through the maps). Replayed by :func:`replay_plan`, a run that fails here fails
    for the network's fit, not for the closed loop with the world."""
    X = coding.encode(sense)
    with config.one_blas_thread():
        y = net.forward(X[:, :-1], index=np.asarray(index), mix=TRAIN_MIX)["y"]
    return np.concatenate([coding.decode(X[:, :1]), coding.decode(y)], axis=1)


def variance_shares(X, **labels) -> dict:
    """Share of the variance of the rows of ``X`` (n, d) explained by each labelling in
    ``labels`` (name -> (n,) labels): 1 − the residual sum of squares about each label's mean
    over the total sum of squares about the grand mean (an R² per labelling, computed alone)."""
    X = np.asarray(X, dtype=float)
    tot = float(((X - X.mean(0)) ** 2).sum())
    out = {}
    for name, lab in labels.items():
        lab = np.asarray(lab)
        means = {v: X[lab == v].mean(0) for v in np.unique(lab)}
        res = float(sum(((X[lab == v] - m) ** 2).sum() for v, m in means.items()))
        out[name] = 1.0 - res / tot if tot > 0 else float("nan")
    return out


def slow_code_shares(net, coding, data, primitive: str = "release") -> dict:
    """Is the slow code primitive-, task- or run-coded? The slow activations at the first onset
    of ``primitive`` (a symbol of ``data["labels"]``, analysis only) in each taught run, the
    input mixed as in training, and the shares of their variance explained by the task and by
    the object's position (:func:`variance_shares`); the rest differs from run to run.

    ``release`` ends tasks 1-3 alike: a slow code with one region per primitive would put its
    onsets together (small shares, little variance), one region per task would give a task
    share near 1. Returns ``task``, ``position``, ``n`` (runs) and ``spread`` (the onsets' RMS
    distance from their mean, norm over the slow units)."""
    lab = np.asarray(data["labels"]).astype(str)[:, :-1]
    X = coding.encode(data["sense"])
    B = len(X)
    with config.one_blas_thread():
        a = net.forward(X[:, :-1], index=np.arange(B), mix=TRAIN_MIX)["a"]
    a = a[..., net.groups()["slow"]]
    rows, states = [], []
    for b in range(B):
        on = np.flatnonzero((lab[b, 1:] == primitive) & (lab[b, :-1] != primitive))
        if on.size:
            rows.append(b)
            states.append(a[b, on[0] + 1])
    if len(rows) < 2:
        return {"task": float("nan"), "position": float("nan"), "n": len(rows), "spread": 0.0}
    S, rows = np.array(states), np.array(rows)
    sh = variance_shares(S, task=data["task"][rows], position=data["position"][rows])
    spread = float(np.sqrt(((S - S.mean(0)) ** 2).sum(1).mean()))
    return {**sh, "n": len(rows), "spread": spread}


def measured_timescales(ep, net) -> dict:
    """Autocorrelation times (e-folding, steps) of the slow and fast units' activity in ``ep``
    (pooled over the robots, each run about its own mean, lags up to the run's length)."""
    g = net.groups()
    units = ep.agent["units"]  # (B, T, N)
    slow, fast = units[..., g["slow"]], units[..., g["fast"]]
    lag = units.shape[1] - 2
    ts = timescales.autocorrelation_time(slow, max_lag=lag)
    tf = timescales.autocorrelation_time(fast, max_lag=lag)
    return {
        "slow": float(np.nanmedian(ts)),
        "fast": float(np.nanmedian(tf)),
        "ratio": float(timescales.timescale_ratio(slow, fast, max_lag=lag)),
    }


# ---------------------------------------------------------------------------------------------
# one τ ratio, from scratch: the unit of the sweep
# ---------------------------------------------------------------------------------------------
def _sizes(scale: str) -> dict:
    # novel training at `book`: the paper's 5000 epochs (``NOVEL_RAMP``, ``HIGHER_TOP_DOWN``).
    # Measured before (task 2 then LR × 2; the book network of 5000 epochs, seed 0, kept best
    # parameters, every run judged in the world): trained at the closed-loop mix of training
    # (0.9) from the start, with only the slow units' incoming weights free, the novel loss
    # stays near that of an untrained network: from re-drawn slow weights its best was 5.55 in
    # 600 epochs at LR and 4.73 in 1500 at 0.005, from the trained ones 5.88 and 5.55 (the
    # basic loss: 0.064); taught with the target as input (mix 0) it converges (0.35-0.36 in
    # 1000 epochs), but acting at 0.9 the robot performs at best "G UD UD UD LR LR R" for task
    # 6 (one LR short, task 2's count then) and "G FB FB FB LR R" for task 7; a schedule 0 →
    # 0.5 → 0.9 with 1500 epochs per phase got task 6 at 1 of 5 positions. Setting only the slow
    # units' potentials, in the world, to those of another task's teaching run at its
    # primitive's onset switches the frozen lower network: task 1 then goes on after UD × 3
    # with LR at 3 of 5 positions, task 3 after its release with a touch at 3 of 5.
    # Measured now (task 2 = LR × 3, its basic network: best loss 0.0725, 18 / 25 tasks in the
    # world; 5000 novel epochs, the mix ramped 0 → 0.9 over the first half, seed 0; ``best``
    # is the lowest loss at 0.9, tasks 6 / 7 out of 5 positions each): only the incoming slow
    # weights free and re-drawn: best 1.66, none at the ramp's end; incoming and top-down free,
    # the incoming re-drawn: best 0.649, 2 / 0 (the same with the ramp over 0.3 of the epochs:
    # 0.628, 1 / 0; from the trained slow weights, none re-drawn: 0.682, 2 / 0); incoming and
    # top-down both re-drawn (this module): 1.94 at the ramp's end against 0.96 with the
    # top-down weights kept; its `book` run gave best 0.98, 2 / 0 with the maps fitted to the
    # padded batch, best 0.55, 1 / 0 with them fitted to the demonstrated steps
    # (``MAP_DEMONSTRATED_ONLY``; the ratio-2 network: 0 / 0). The novel loss
    # is high everywhere, not only at the new transitions: at mix 0, per step, 0.43 during the
    # reach (the basic network at 0.9: 0.15-0.17), 1.04 during task 7's touch; at 0.9 2.1 in
    # the touch and 1.4 in task 7's release. No run touched the box after task 7's release:
    # the robot goes home, or moves the box again. So the higher network learns to reuse the
    # lower one's primitives only partly within 5000 epochs, and never the touch after a
    # release (a movement the lower network has only made from home, task 5). Keeping the
    # higher network and starting from recognised intentions: see ``NOVEL_REDRAW``
    return {
        "epochs": config.by_scale(30, BOOK_EPOCHS, 5000, scale),
        "novel_epochs": config.by_scale(20, 5000, 5000, scale),
        "positions": config.by_scale(("0", "4"), None, None, scale),
        "sweep_ratios": config.by_scale((1.0, 14.0), (2.0, 14.0), RATIOS, scale),
        "sweep_repeats": config.by_scale(1, 1, 5, scale),
        "noise_trials": config.by_scale(1, 2, 5, scale),
    }


def basic_and_novel(*, ratio: float, scale: str, seed: int, progress: bool = False,
                    keep: bool = False) -> dict:  # fmt: skip
    """Train the basic tasks at τ_s/τ_f = ``ratio`` from scratch, then the novel tasks with only
    the higher network trained (``NOVEL_REDRAW``, ``NOVEL_C0``); judge both in the world.

    Returns plain numbers (a sweep task): ``basic_rmse``, ``additional_rmse``,
    ``basic_success``, ``novel_success`` (per novel task), and with ``keep`` also the objects.
    """
    sz = _sizes(scale)
    basic = task_data(mt.BASIC_TASKS, seed=seed, positions=sz["positions"])
    coding = make_coding(basic["sense"], seed=seed + 1,
                         lengths=basic["lengths"] if MAP_DEMONSTRATED_ONLY else None)  # fmt: skip
    B = len(basic["task"])
    net = make_network(coding, B, ratio=ratio, seed=seed + 2)
    hist = train(net, coding, basic["sense"], sz["epochs"], progress=progress,
                 desc=f"basic, τ ratio {ratio:g}", slow_noise=TRAIN_SLOW_NOISE,
                 noise_seed=seed + 6)  # fmt: skip
    basic_rmse = decoded_rmse(net, coding, basic["sense"], np.arange(B))
    ep = act(net, coding, basic, np.arange(B))
    jb = judge_episode(ep, basic["task"])
    out = {
        "ratio": float(ratio),
        "basic_rmse": basic_rmse,
        "basic_loss": training_loss(net, coding, basic["sense"], np.arange(B)),  # kept params
        "basic_success": float(jb["success"].mean()),
    }
    novel = task_data(mt.NOVEL_TASKS, seed=seed + 3, positions=sz["positions"])
    before = {k: v.copy() for k, v in net.params.items()}
    new = net.add_sequences(len(novel["task"]))
    net.params["c0"][new] = config.rng(seed + 5).normal(0.0, NOVEL_C0_STD, (len(new), N_INTENTION))
    if NOVEL_C0 == "recognised":
        rows = recognised_intentions(net, coding, novel["sense"], np.arange(B))
        net.params["c0"][new] = net.params["c0"][rows]
        out["novel_c0_from"] = [int(r) for r in rows]
    elif NOVEL_C0 != "random":
        raise ValueError(f"NOVEL_C0 must be 'random' or 'recognised', got {NOVEL_C0!r}")
    if NOVEL_REDRAW:
        randomize_slow(net, seed=seed + 4)
    mask = slow_trainable(net, new)
    nh = train_novel(net, coding, novel["sense"], sz["novel_epochs"], index=new, trainable=mask,
                     progress=progress, desc=f"novel, τ ratio {ratio:g}")  # fmt: skip
    out["additional_rmse"] = decoded_rmse(net, coding, novel["sense"], new)
    out["additional_loss"] = training_loss(net, coding, novel["sense"], new)
    epn = act(net, coding, novel, new)
    jn = judge_episode(epn, novel["task"])
    out["novel_success"] = [float(jn["success"][novel["task"] == k].mean()) for k in mt.NOVEL_TASKS]
    if keep:
        out.update(
            net=net, coding=coding, basic=basic, novel=novel, hist=hist, novel_hist=nh,
            episode=ep, judged=jb, novel_episode=epn, novel_judged=jn, before=before,
            mask=mask, new_rows=new,
        )  # fmt: skip
    return out


def sweep_task(ratio: float, scale: str, seed: int) -> dict:
    """One point of the τ-ratio sweep (a top-level function, so sweep workers import it); its
    five numbers, and the task's own ``seconds`` (wall) and ``cpu_seconds`` (its process's CPU
    time, what ``benchmarks/paper_scale.py`` reads from a paper run's cache)."""
    with config.clocked() as clock:
        out = basic_and_novel(ratio=ratio, scale=scale, seed=seed)
    row = {k: out[k] for k in ("ratio", "basic_rmse", "additional_rmse", "basic_success",
                               "novel_success")}  # fmt: skip
    return {**row, **clock}


def sweep_tasks(scale: str, seed: int) -> list[dict]:
    """The τ-ratio sweep's tasks at ``scale`` (at ``book`` and ``quick`` without the main
    network's ratio, which :func:`run` measures itself); what a ``cache_dir`` holds."""
    sz = _sizes(config.check_scale(scale))
    ratio0 = TAU_SLOW / TAU_FAST
    tasks = []
    seeds = config.spawn_seeds(seed, len(sz["sweep_ratios"]) * sz["sweep_repeats"])
    i = 0
    for r in sz["sweep_ratios"]:
        for _ in range(sz["sweep_repeats"]):
            if scale != "paper" and r == ratio0:
                i += 1
                continue  # the main network is this point
            tasks.append({"ratio": float(r), "scale": scale, "seed": int(seeds[i])})
            i += 1
    return tasks


# ---------------------------------------------------------------------------------------------
# the experiment
# ---------------------------------------------------------------------------------------------
def run(scale: str = "book", seed: int = 0, progress: bool = True, *, jobs: int = 1,
        scheduler=None, cache_dir=None) -> Result:  # fmt: skip
    """Tani (2014, §III-C) at ``scale``; every behaviour judged in the humanoid world.

    Sizes (quick / book / paper): basic training 30 / 5000 / 5000 epochs (paper 5000), novel
    training 20 / 5000 / 5000 (paper 5000); positions 2 / 5 / 5; the τ-ratio sweep over {1, 14} / {2, 14} /
    {1, 2, 5, 10, 14} with 1 / 1 / 5 repetitions (the book's ratio 14 is the main network);
    noise trials 1 / 2 / 5 per task and position.
    """
    from seqbook.parallel import sweep

    scale = config.check_scale(scale)
    sz = _sizes(scale)
    res = Result()
    m, arr = res.metrics, res.arrays
    ratio0 = TAU_SLOW / TAU_FAST

    # 1-3. the main network: basic tasks, the world, the novel tasks
    main = basic_and_novel(ratio=ratio0, scale=scale, seed=seed, progress=progress, keep=True)
    net, coding, basic = main["net"], main["coding"], main["basic"]
    B = len(basic["task"])
    m["train_rmse"] = main["basic_rmse"]
    m["task_success"] = main["basic_success"]
    jb = main["judged"]
    m["task_success_per_task"] = [float(jb["success"][basic["task"] == k].mean())
                                  for k in mt.BASIC_TASKS]  # fmt: skip
    # the same intentions in the default world (6 mm grasp, 5 mm clap and touch tolerances)
    base_net = _restored(net, main["before"], B)
    ep_default = act(base_net, coding, basic, np.arange(B), record_states=False,
                     world_params=hum.WorldParams())  # fmt: skip
    m["task_success_default_world"] = float(
        judge_episode(ep_default, basic["task"])["success"].mean()
    )
    ts = measured_timescales(main["episode"], main["net"])
    m["slow_fast_timescale_ratio"] = ts["ratio"]
    m["tau_slow_measured"], m["tau_fast_measured"] = ts["slow"], ts["fast"]
    m["novel_task_success"] = main["novel_success"]
    m["novel_train_rmse"] = main["additional_rmse"]
    # the kept-best whole-batch KL at TRAIN_MIX of the basic and of the novel training
    m["basic_train_loss"], m["novel_train_loss"] = main["basic_loss"], main["additional_loss"]
    # the novel tasks' two controls (no closed loop): the taught joints through the maps, and
    # the network's own one-step predictions on the taught runs, each replayed in the world
    nv = main["novel"]
    for key, plan in (
        ("novel_coded_replay_success", coding.decode(coding.encode(nv["sense"]))),
        ("novel_prediction_replay_success",
         own_predictions(net, coding, nv["sense"], main["new_rows"])),
    ):  # fmt: skip
        ok = replay_plan(plan, nv["object_xy"], nv["task"])["success"]
        m[key] = [float(ok[nv["task"] == k].mean()) for k in mt.NOVEL_TASKS]
    before, mask = main["before"], main["mask"]
    change = 0.0
    for k, v in before.items():
        now = net.params[k][: v.shape[0]] if k == "c0" else net.params[k]
        frozen = ~mask[k][: v.shape[0]] if k in mask else np.ones(v.shape, bool)
        change = max(change, float(np.abs(now - v)[frozen].max(initial=0.0)))
    m["frozen_max_change"] = change
    # where the basic network's slow units call a shared primitive: by task, by position, or
    # per run (the module docstring)
    m["slow_code_release_shares"] = slow_code_shares(base_net, coding, basic, "release")
    m["n_epochs"], m["n_novel_epochs"], m["n_fast"] = sz["epochs"], sz["novel_epochs"], N_FAST
    ep = main["episode"]
    g = net.groups()
    arr.update(
        history=main["hist"],
        novel_history=main["novel_hist"],
        teach_sense=basic["sense"],
        teach_labels=basic["labels"].astype(str),
        task=basic["task"],
        position=basic["position"],
        gen_sense=ep.sensation,
        gen_fast=ep.agent["units"][..., g["fast"]],
        gen_slow=ep.agent["units"][..., g["slow"]],
        gen_success=jb["success"],
        gen_symbols=np.array([" ".join(sy) for sy in jb["symbols"]]),
        novel_teach_sense=main["novel"]["sense"],
        novel_teach_labels=main["novel"]["labels"].astype(str),
        novel_task=main["novel"]["task"],
        novel_object_xy=main["novel"]["object_xy"],
        novel_gen_sense=main["novel_episode"].sensation,
        novel_gen_fast=main["novel_episode"].agent["units"][..., g["fast"]],
        novel_gen_slow=main["novel_episode"].agent["units"][..., g["slow"]],
        novel_gen_success=main["novel_judged"]["success"],
        novel_gen_symbols=np.array([" ".join(sy) for sy in main["novel_judged"]["symbols"]]),
        obj_pos=ep.world["obj_pos"],
        joints=ep.world["q"],
    )
    # ``model``: after the novel training; ``basic_model``: as the basic training left it
    res.model, res.basic_model, res.coding = net, base_net, coding

    # 4. slow-unit noise: repetition counts change, primitives still finish
    rng = config.rng(seed + 10)
    rows = np.tile(np.arange(B), sz["noise_trials"])
    data = {"T": basic["T"], "object_xy": basic["object_xy"][rows]}
    epn = act(base_net, coding, data, rows, hooks=[noise("slow", SLOW_NOISE, rng, what="u")],
              record_states=False)  # fmt: skip
    jn = judge_episode(epn, basic["task"][rows])
    m["perturbed_slow_count_error"] = float(jn["count_error"].mean())
    m["perturbed_slow_aborted"] = float((jn["aborted"] > 0).mean())
    m["perturbed_slow_success"] = float(jn["success"].mean())
    arr["noise_symbols"] = np.array([" ".join(s) for s in jn["symbols"]])

    # 5. the τ-ratio sweep (Fig. 12)
    tasks = sweep_tasks(scale, seed)
    done = sweep(sweep_task, tasks, n_jobs=jobs, scheduler=scheduler, cache_dir=cache_dir,
                 progress=progress, desc="τ ratio sweep")  # fmt: skip
    if scale != "paper":
        done.append({k: main[k] for k in ("ratio", "basic_rmse", "additional_rmse",
                                          "basic_success", "novel_success")})  # fmt: skip
    sweep_rows = []
    for r in sz["sweep_ratios"]:
        pts = [d for d in done if d["ratio"] == float(r)]
        sweep_rows.append(
            {
                "ratio": float(r),
                "basic_rmse": float(np.mean([d["basic_rmse"] for d in pts])),
                "additional_rmse": float(np.mean([d["additional_rmse"] for d in pts])),
                "basic_success": float(np.mean([d["basic_success"] for d in pts])),
                "novel_success": [
                    float(np.mean([d["novel_success"][j] for d in pts]))
                    for j in range(len(mt.NOVEL_TASKS))
                ],  # fmt: skip
                "n": len(pts),
            }
        )
    m["ratio_sweep"] = sweep_rows
    _add_claims(res)
    return res


def _add_claims(res: Result) -> None:
    m = res.metrics
    src = f"{_TANI14}, §III-C"
    res.add_claim(
        "The basic tasks are learned to a small error",
        0.009,
        round(m["train_rmse"], 4),
        m["train_rmse"] < 0.03,
        id="train_rmse",
        source=f"{src} (RMSE after 5000 epochs)",
        criterion="decoded one-step RMSE of the scaled sensation < 0.03 (ours, [0, 1] joints)",
    )
    res.add_claim(
        "Every task is performed at every object position, judged in the world",
        "24 / 25",
        round(m["task_success"], 3),
        m["task_success"] >= 0.8,
        id="task_success",
        source=src,
        criterion="share of task × position runs whose primitive sequence and counts, read from "
        "the object and events, are the task's and that end at home ≥ 0.8",
    )
    r = m["slow_fast_timescale_ratio"]
    res.add_claim(
        "Slow context units change much more slowly than fast ones",
        "slow units change slowly (Fig. 10, 11)",
        round(r, 2),
        bool(np.isfinite(r) and r > 2.0) or bool(r == np.inf),
        id="slow_is_slower",
        source=f"{src}, Fig. 10-11",
        criterion="median e-folding time of the slow units' activity in the world / that of the "
        "fast units > 2",
    )
    ns = m["novel_task_success"]
    res.add_claim(
        "Novel tasks 6 and 7 are composed by retraining only the slow network",
        "both succeed",
        ns,
        all(s >= 0.8 for s in ns),
        id="novel_tasks",
        source=f"{src}, Fig. 11",
        criterion="each novel task succeeds at ≥ 80 % of the positions, judged in the world",
    )
    res.add_claim(
        "Fast, I/O and old intention parameters stay exactly as they were",
        "only the higher network's weights change",
        m["frozen_max_change"],
        m["frozen_max_change"] == 0.0,
        id="frozen_unchanged",
        source=src,
        criterion="max |Δ| over all frozen entries == 0",
    )
    rows = m["ratio_sweep"]
    basic = [row["basic_rmse"] for row in rows]
    add = {row["ratio"]: row["additional_rmse"] for row in rows}
    res.add_claim(
        "The basic-task error hardly depends on the τ ratio",
        "almost constant",
        [round(b, 4) for b in basic],
        max(basic) < 1.5 * min(basic),
        id="sweep_basic_flat",
        source=f"{src}, Fig. 12",
        criterion="max / min basic RMSE over the swept ratios < 1.5",
    )
    small = [a for rt, a in add.items() if rt < 5]
    large = [a for rt, a in add.items() if rt >= 5]
    rises = bool(small and large and min(small) > 1.2 * max(large))
    res.add_claim(
        "The additional-task error rises for ratios below 5",
        "rises below 5",
        {f"{k:g}": round(v, 4) for k, v in add.items()},
        rises,
        id="sweep_additional_rises",
        source=f"{src}, Fig. 12",
        criterion="every swept ratio < 5 has additional RMSE > 1.2 × the largest at ratio ≥ 5",
    )
    fail = [row for row in rows if row["ratio"] <= 2]
    ok = [row for row in rows if row["ratio"] >= 5]
    holds = (
        bool(fail and ok)
        and all(min(row["novel_success"]) < 0.8 for row in fail)
        and all(min(row["novel_success"]) >= 0.8 for row in ok)
    )
    res.add_claim(
        "With τ ratio 1 or 2 the novel tasks fail; with 5 or more they succeed",
        "ratios 1-2 fail both novel tasks",
        {f"{row['ratio']:g}": row["novel_success"] for row in rows},
        holds,
        id="sweep_novel_fail_small_ratio",
        source=f"{src}, Fig. 12",
        criterion="at every swept ratio ≤ 2 a novel task succeeds < 80 %, at every ratio ≥ 5 "
        "both ≥ 80 %",
    )
    ce, ab = m["perturbed_slow_count_error"], m["perturbed_slow_aborted"]
    res.add_claim(
        "Noise on the slow units changes repetition counts by about one, while every primitive "
        "still finishes",
        "counts ±1, primitives intact",
        {"count_error": round(ce, 3), "aborted_share": round(ab, 3)},
        0.0 < ce <= 1.5 and ab <= 0.2,
        id="slow_noise_counts",
        source=OURS + f" (after {src}: fluid compositionality)",
        criterion="0 < mean |count − taught| ≤ 1.5 and ≤ 20 % of runs with an unfinished primitive",
    )
