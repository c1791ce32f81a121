"""Chapter 06: behaviour primitives from competing experts (Tani, Nishimoto & Paine 2008, exp. 2).

Sixteen CTRNN experts (τ = 5) compete to predict the humanoid's sensation (2 head angles that
track the object, 8 arm joints); softmax gates on their windowed errors decide which expert
speaks, and each expert learns where its gate is open (:class:`seqbook.nn.experts.GatedExperts`).
A slower CTRNN (τ = 20) learns to predict the experts' error vector from its own previous
prediction, the vision and a task vector, and in generation it opens the gates top-down
(:class:`seqbook.nn.experts.ExpertHierarchy`). Three tasks (§4.2): ``touch_both`` (grasp with
both hands, let go, home), ``lift_3x`` (grasp, up and down three times, release, home) and
``alternate_touch_8x`` (eight alternating touches, home), the object at training positions 0–5
and test positions 6–8 (layout ``tani2008_exp2`` of :mod:`seqbook.tasks.positions`).

**Developmental tutoring** (§4.2) runs through :mod:`seqbook.loop`: session 1 is passive
guidance (the tutor moves the arms); in sessions 2 and 3 the robot acts under its own network
at :data:`BLEND` of the command while the tutor supplies the rest
(``seqbook.loop.blend(network, tutor, 0.5)``), and the blended trajectories — what the robot
sensed — are re-learned starting from the previous weights. The baseline trains a fresh network
once on the session-1 data with the same total epochs.

Every success is judged **in the world** (:mod:`seqbook.loop.judge_cycles`): cycles counted
from the object's height, the object never dropped, touches that alternate, the hands back
home. Metrics (names of the book's issue #15; per-task values are lists in task order 1, 2, 3):

* ``task_success_train``, ``task_success_test``: after session 3, closed loop in the world;
* ``batch_task_success``: the baseline (the paper: tasks 2 and 3 fail without development);
* ``session_success``: per session (after its training) and task, training positions;
* ``n_active_experts``: experts whose gate is the open one on ≥ :data:`ACTIVE_SHARE` of the
  steps the robot generates after session 3;
* ``primitive_gate_purity``: with the tutor's primitive labels (never a network input), the
  share of the steps of each (task, primitive) whose dominant gate is that primitive's usual one;
* ``pantomime_cycles_task2``: task 2 with vision cut after step 0 (the network reads its own
  prediction of the head angles: per-dim mix 1) and the object taken out of reach; the hands'
  up–down cycles counted from the world (paper: the 3 cycles are reproduced);
* ``frozen_vision_cycles_task2``: the same with the vision input frozen as if the object stood
  still at the centre (paper: the movement freezes);
* ``sigma_sweep``: gate entropy and mean success for three values of σ² (our addition);
* ``replayed_gates_success``, ``imagined_success``: diagnostics level by level
  (:func:`level_diagnostics`): the experts alone under the gates they chose on session 3's
  data, and the hierarchy's motor imagery played in the world;
* ``release_gate_overhang``: how many steps the gate of task 2's last put-down stays dominant
  into the tutor's release (:func:`gate_overhang`), in the posterior gates on session 3's data
  and in the robot's own runs (``{}`` at quick, whose runs end before the release);
* ``lift_amplitude_task2``: task 2's lifts level by level in mm (:func:`lift_amplitudes`: the
  data, the experts' prediction teacher-forced and as in training, the robot alone, the robot
  seeing the data's vision, the box), per training position of session 3's data (``{}`` at
  quick).

**Why the lifts grew and the touches fell short** (measured 2026-12-18, session 13; book, seed 0,
the networks after each session of the run with :data:`HIGHER_LEAD` 5, before
:data:`TRAIN_MIX_BLENDED`; the training positions without jitter; :func:`lift_amplitudes`). Task 2,
the hands' mean peak height above the box's rest over the three cycles at positions 3-5, in mm,
after sessions 1 / 2 / 3: the tutor 58 (its command in session 1); the data learned 58 / 61 / 60;
the lower level's teacher-forced prediction on them 56 / 62 / 63; its closed-loop run as in
training (arms fed back, the data's gates and vision) 58 / 62 / 63; the experts under those gates
replayed in the world 58 / 63 / 61; the robot alone 55 / 68 / 72.5 (the box 49 / 69 / 79); the
robot alone seeing the data's vision instead of the world's (:class:`ReplayVision`) 58 / 63 / 63.
So the controller adds nothing (gain 1: the next sensed joints are the command), nor do the
gates (replayed, 61 mm), and the learned movement grows by only 5 mm (the blended data carry half
of the robot's own overshoot, 60-61 mm: the tutor's correction halves it). The rest, 10 mm of the
hands and 20 of the box, arises in the world's loop through vision: with the data's vision the
robot alone does task 2 at all six positions after session 3 (6 / 6 against 3 / 6; task 1 6 / 6
too). After session 1 there is no such loop (55 against 58), nor in the batch network (session-1
data, 3200 epochs: 56 / 58; task 2 5 / 6). Why it grows over sessions 2-3: the experts' arm input
is their own prediction (:data:`TRAIN_MIX`), so in the blended data — where the arms go halfway
between the network's and the tutor's command — the only input that says where the arms really
are is the vision of the box they hold; the experts learn to follow the seen box, and in the
world the box they see is the one they lift. Task 3's touches, positions 0-2, the hands' closest
distance to the box's surface (negative: pressed in): the tutor -4 mm; after session 1
teacher-forced +4, closed loop +4, the robot +4; after session 3 the blended data +1 (the tutor
halves the robot's shortfall), teacher-forced +6, closed loop +6, replayed gates +6, the robot +9
(the data's vision changes nothing: the box does not move). There the error is in the fit itself
(7-10 mm short already teacher-forced), which the blended data of sessions 2-3 feed back, plus
3 mm from the top-down gates; the batch network stops +2 mm (teacher-forced) and +4 (robot) short
and fails at positions 0-2 too.

*The fix, by probe first* (the same session-1 network, sessions 2-3 re-run with the experts'
input mix of those sessions changed; the rule written before the run: adopt only if the robot
alone after session 3 succeeds in more of the 18 training runs than the unchanged code, no task
loses more than one run, and the lower level's loss is not more than 20 % higher): unchanged 11
of 18 ([5, 3, 3] per task; the box's peak at positions 3-5 85-89 mm), the arms half fed back 12
(73-74 mm), the arms teacher-forced 13 (68-75 mm), **the head angles half the network's own
prediction 15** ([6, 6, 3]; 68-70 mm; loss 5.80e-4 against 5.94e-4): adopted as
:data:`TRAIN_MIX_BLENDED`, sessions 2-3 only (session 1's data have no blended arms; the batch
baseline and the σ² sweep, trained on them, keep :data:`TRAIN_MIX`). Task 3 at positions 0-2 is
not helped by any of them. The whole book run (seed 0; before / after): task success **[0.92, 0.5, 0.5] /
[1, 0.83, 0.5]**, test positions [1, 0.67, 1] / [1, 1, 1], batch (unchanged code) [0.5, 1, 0.5];
the hands' lift at positions 3-5 (``lift_amplitude_task2``) 63-66 mm alone, 60-64 with the data's
vision (the box 66-67 mm, was 79 on average); the one failure of task 2 is now position 0, whose
lifts stay low (the box 37-46 mm; a cycle needs 40); 7 / 7 experts, purity 0.697 / 0.697,
pantomime / frozen-vision cycles 3 / 1 and 3 / 1, ``replayed_gates_success`` [1, 0.33, 0.5] /
[1, 0.67, 0.5], ``imagined_success`` [0.83, 1, 0.5] / [0.33, 0.5, 0.5]; the robot's release gate
opens at step 82-83, 1-2 steps before the tutor's release (``release_gate_overhang`` "robot" then
counts that gate's own 11-12 steps; posterior 4-5); the lower level's loss after session 3
5.94e-4 / 5.80e-4, the higher level's 8.37e-4 / 8.02e-4; 4 / 5 of the 9 claims (the test
positions gained); 331 / 311 CPU s (14.2 min wall at load 6-7; the whole chapter at book
353 CPU s = 5.9 CPU-min with nbconvert, 7.9 min wall, the same metrics as this run). Still failing: task 3 at
positions 0-2 (the touches short, above), task 2 at position 0, the gates' purity (0.697 < 0.7)
and the batch contrast (the batch network never meets blended data, so nothing here changes
it). Seed 1, the same comparison (before / after): task success [0.75, 0.33, 0.33] / [0.67,
0.5, 0]: task 2 gains two runs, task 1 loses one, task 3 four; test positions [1, 0.33, 0.33] /
[1, 0.83, 0.33]; batch [0.42, 0.58, 0.33] (unchanged code); 5 / 6 experts, purity 0.732 / 0.666
(the claim lost), pantomime / frozen 3 / 0 both, replayed gates [0.83, 0.17, 0.33] both, imagery
[0.33, 0.17, 0] / [0.17, 0.33, 0]; the lower level's loss 6.13e-4 / 5.42e-4; 5 / 4 of the 9
claims; 352 / 371 CPU s. There the loop through vision works the other way at positions 0-2: the
robot alone lifts the hands 41-49 mm (the box 28-43) where it lifts 54-59 with the data's vision
(positions 3-5: 60-70 / 64-65). Over both seeds the robot alone succeeds in 42 of the 72 training
runs instead of 40 and in 31 of the 36 test runs instead of 26: adopted for that, with the
caveat that on seed 1 the gain is in task 2 only.

*For task 3, measured after it and not adopted* (the same probe and rule, seed 0, with
:data:`TRAIN_MIX_BLENDED`, against its 15 of 18, [6, 6, 3] per task): re-learning, in the arm dims
of sessions 2-3, the tutor's corrected command instead of the joints the arms reached (the head
angles as sensed) gives 13 of 18, [2, 6, 5]: the touches at positions 0-2 come 3-4 mm nearer the
box (+1.6 to +3.4 mm above its surface; the adopted book run's +5.5 to +7.3) and two more
succeed, but task 1 loses four runs; the tutor correcting
twice the gap (:data:`TUTOR_CORRECTION` 2) gives 11, [3, 5, 3] (touches +5.5 to +6.4 mm; the
blended runs of task 3 fail more often, 0.33 and 0.67).

**Task 3's touch depth as a fitting problem** (measured 2026-12-18, session 14; book, seed 0; the
lower level's prediction reading task 3's data, the 6 runs × 8 touches; a touch's *bottom* is the
touching hand's lowest step in the data and its neighbours, 14 % of the steps). The session-1
network on session-1 data: the touching hand's gap to the box's top at the bottoms is -3.6 mm in
the data (the tutor presses in), +3.5 teacher-forced, +3.9 closed loop as in training; yet the
worse hand's error is no larger there than elsewhere (10.2 against 13.8 mm; height 7.6 against
8.3), the data's hand acceleration is not higher (5.1 against 5.9 mm/step²), the best single
expert is hardly better than the gated output (9.8 against 10.2 mm), and no gate switches there
(0.014 switches per step against 0.048 elsewhere): one expert holds all of task 3 per row of
positions (expert 12 at the near positions 0-2, 6 at 3-5, dominant on 56-71 % of the steps). So
the bottom is neither a short, under-weighted segment nor shared by two experts: it is the fit's
general precision (a change of 0.01 in one scaled joint moves the hand 2-6 mm at a touch's
bottom; the joints there are mid-range, 0.17-0.75, so the logistic readout is not saturated),
with the prediction lying above the data's minimum. After session 3
(on its data) the far row fits (-1.2 to +0.2 mm teacher-forced, expert 6 open at 0.94-1.0) and
the near row does not (+4.4 to +5.8 mm, expert 12 open at only 0.68-0.76; the blended data
themselves touch only -0.6 to +1.4 mm there). In the world (:func:`touch_gaps`; the chapter's
figure of task 3's touches) the robot's right hand touches at
positions 0-2 (-0.3 to +4.7 mm) but its left hand, after a first touch, stops 7-12 mm above the
box (the world's touch tolerance is 5 mm): one left onset, 2 alternations of the 8.

Four choices where the paper is silent, probed with the rule written before the runs
(``lead14/h15/RULE.md``: the robot alone after session 3 at the 18 training runs must beat the
unchanged code, no task losing more than one run, the lower level's loss at most 20 % higher):
unchanged 15 of 18 ([6, 6, 3] per task, loss 5.80e-4); session 1's Adam rate decaying (cosine)
from 0.01 to 0.001, 11 ([3, 3, 5], 6.05e-4); 3000 session-1 epochs instead of 2000, 14 ([6, 5, 3],
5.50e-4; the near touches +2.8 to +4.2 mm but still 1-3 alternations); the tutor resting the hand
0.2 s on the box at each touch (``touch_left``/``touch_right`` ``dwell``), 13 ([6, 6, 1], 6.35e-4;
task 3 then takes 166 of the 170 steps and the robot is not home at the end), and the same with
180 steps per run, 9 ([1, 6, 2], 6.08e-4). None adopted. Each of them retrains session 1, and
which row of positions task 3 fails in changes with it (with the 180-step dwell the near row
succeeds after session 1 and the far row fails, after session 3 the reverse; with the dwell at 170
steps the near row's touches reach the box after session 1, -1.2 to +1.9 mm), so at 18 runs these
comparisons mostly measure where session 1's training lands. A smaller error window
(:data:`WINDOW` 5, session 12) and a smaller σ² (2.5e-5, above) had been measured before and were
not repeated.

*Seed 1's failures in the world* (its book run with :data:`TRAIN_MIX_BLENDED`, 12 runs per task,
the episodes of ``task_success_train`` replayed): task 1 (0.67) fails at positions 0 and 5, where
the worse hand stops 0.3-2.9 mm outside the grasp window and nothing is grasped; task 2 (0.5)
fails at positions 0-2, where the box is grasped but lifted only 24-39 mm per cycle (a cycle
needs 40), so no cycle counts (positions 3-5: 3 cycles, the box 56-81 mm up); task 3 (0) fails
everywhere: at positions 0-2 the touches stop 8.4-12.5 mm above the box (0-1 alternations), at
3-5 they come within 1.8-6.5 mm and the alternation breaks after 2-6 of the 8.

*Quick* (2026-12-18, session 14): 800 + 200 + 200 epochs for the experts and 300 + 100 + 100 for
the higher level (before 6 + 2 + 2 and 10 + 4 + 4), runs of 60 steps as before, so that the robot
does task 1, the only task that fits in 60 steps: seed 0 task success [0.83, 0, 0], test
positions [0.67, 0, 0], batch [0.67, 0, 0]; 38 CPU s for :func:`run`, the whole chapter 51-57 CPU s
(nbconvert, two runs; before 16).

**Why task 2 counted a fourth lift** (measured 2026-12-18, session 12; the book network of seed 0
with :data:`TUTOR_TIMING` 0 and the trailing target, task 2 at the training positions without
jitter). The tutor's task 2 is approach (steps 0-15), grasp (16-23), three lifts and put-downs
(24-83, 10 steps each), release (84-91) and home. In the posterior gates of the final experts on
session 3's data one expert (13) is dominant through all three cycles (from step 22-26 to
88-89): a single expert makes the whole oscillation, and "three done" is nothing but the
switch to the release gate (10), which the higher level times from its slow state. The higher
level does that faithfully: run as in its training (its own code fed back, the data's vision)
its dominant gate agrees with the posterior one on 94.5 % of task 2's steps (code MSE 0.0006),
and in the world, closed loop, it switches at the same steps within one (89-91). So the count
is neither lost in the world nor wrong in the higher level. What is wrong is the target it
learned: the lower level's window trails (the mean of the last :data:`WINDOW` = 10 errors), so
the posterior release gate opens 5-6 steps after the tutor's release has begun (the robot's:
6-7 steps, :func:`gate_overhang`) and the lift expert was trained with its gate open both
where the hands rise again (after the first two put-downs) and where they stay down (the
release's first steps). In the world it starts a fourth rise (the box 18-35 mm up at step 90)
before the release gate opens, and the hands part with the box in the air: dropped in 6 of 6
runs. Replaying the robot's own top-down gates with the part from step 84 on advanced by 0, 2,
4, 6, 8 steps (:class:`GateReplay`) gives task 2 in 0, 4, 5, 5, 5 of 6 runs (position 0 counts
one cycle in all). Seed 1's network has the same structure (the lift gate from step 27 to
85-88; open-loop agreement 0.781).

Two changes where the paper leaves the choice open, judged by the robot's success on the
training positions:

* *A shorter window* (:data:`WINDOW` 5; book run, seed 0, not adopted): the posterior release
  gate is then only 0-3 steps late, but the higher level skips that short gate and the robot's
  lift gate overhangs 7-8 steps; the lifts get worse too (0 cycles in all 6 runs). Task success
  [0.67, 0, 0.17] (window 10: [0.83, 0, 0.5]), test [1, 0, 0], batch [1, 0, 0.5], purity 0.713,
  pantomime / frozen 1 / 1, 3 of the 9 claims; 324 CPU s.
* *The higher level's target centred* (:data:`HIGHER_LEAD` = ``WINDOW // 2``, adopted): its
  target at step t is the windowed error of step t + 5, i.e. the experts' error averaged over a
  window centred on t. Probe first (only the higher level retrained, fresh, 1600 epochs, on the
  same network's session-3 data): leads 0 / 3 / 5 / 7 give task 2 0 / 0.17 / 0.5 / 0.5, tasks 1
  and 3 0.83 and 0.5 throughout, the robot's overhang 5-7 / 4 / 1-2 steps. The whole book run
  (seed 0; before / after): task success **[0.83, 0, 0.5] / [0.92, 0.5, 0.5]**, test positions
  [1, 0, 0.5] / [1, 0.67, 1], batch (which gets the same lead) [0.58, 0.67, 0.17] / [0.5, 1,
  0.5], the release gate's overhang in the robot 1-3 steps (posterior unchanged, 5-6), 7 / 7
  experts, purity 0.699 / 0.697, pantomime / frozen-vision cycles 4 / 2 and 3 / 1,
  ``replayed_gates_success`` [1, 0.5, 0.17] / [1, 0.33, 0.5], ``imagined_success`` [0.33, 0,
  0] / [0.83, 1, 0.5]; the lower level's loss after session 3 6.05e-4 / 5.94e-4, the higher
  level's 7.2e-4 / 8.4e-4 (a different target); 3 / 4 of the 9 claims (the pantomime and the
  frozen-vision freeze gained, development beats batch lost: batch now does task 2 in 12 of 12
  runs); 337 / 331 CPU s. Task 2 now fails only at positions 3-5 (training positions, no
  jitter): there the robot lifts the box higher than the tutor (73-89 mm against 57) and the
  third put-down has not reached the table when the release gate opens (8 mm at step 85), so
  the hands let go above the 10 mm of a drop: a matter of the experts' amplitude, not of the
  count. Task 3 fails at positions 0-2 the same way: the touches stop 3-13 mm above the box
  (8 alternations at positions 3-5, 2 at 0-2).
* Seed 1, the same comparison (session 11's run / this one): task success [0.75, 0.33, 0.08] /
  [0.75, 0.33, 0.33], test [1, 0.33, 0.33] / [1, 0.33, 0.33], batch [0.33, 0.25, 0.5] / [0.42,
  0.58, 0.33], 5 experts active, purity 0.652 / 0.732, pantomime / frozen 4 / 1 and 3 / 0,
  replayed gates [0.83, 0.33, 0.33] / [0.83, 0.17, 0.33], imagery [0.33, 0.17, 0]; the release
  gate's overhang 4-6 steps in the posterior and 1-5 in the robot (its lag was 2-5 before, so
  the lead gains less here); 3 / 5 of the 9 claims (the gates' purity, the pantomime and the
  frozen-vision freeze gained); 412 / 352 CPU s. Task 2 at the training positions without
  jitter: positions 0-2 lift the box only 27-38 mm (a cycle needs 40), position 3 drops it.
**Diagnosis** (for the chapter; not part of the claims): :func:`grasp_window_miss` measures
from the world's record how far the worse hand stayed from the world's grasp window, and
:func:`one_step_hand_errors` compares the lower level's one-step prediction of the hands with
"the arms stay put". With the tutor's timing varied (0.1, before :data:`TUTOR_TIMING`), where
the robot's own runs failed its strokes were shallower than the taught ones (task 1: the hands
stopped millimetres short of the grasp window; task 2: the lifts stayed below the cycle's 4 cm),
and the experts' one-step prediction of the hands was no better than staying put (the
chapter's §12 shows the numbers of its run).

**The tutor keeps one rhythm** (adopted 2026-12-18, later: :data:`TUTOR_TIMING` = 0; before, the
tutor library's 0.1; the numbers of this section and of those below were measured with the
higher level's trailing target, before :data:`HIGHER_LEAD`). Where the closed-loop error came from, measured on the session-1 network
(book, seed 0, timing 0.1), worse hand against the tutor's, mean over task 1's grasp primitive:
the one-step prediction (teacher forced) 13.9 mm, the closed-loop training run (the arms fed
back, posterior gates) 13.1 mm, the best single expert of each step 12.7 mm, the experts under
those gates replayed in the world 13.1 mm, the robot under the higher level's gates 14.6 mm. So
neither the drift of the closed loop, nor the world, nor the blend of experts at the boundaries
explains the miss: the fit itself is off, and in the same way for every expert. The cause is the
tutor's random rhythm: each segment's duration varies by 10 %, so the six demonstrations of a
task (one per position) are out of phase by up to 5-8 steps at task 1's later primitives and up
to 9 at task 3's (a grasp lasts 8 steps, a lift 10, a touch 15), and task 1's hands are inside
the grasp window for only 5-6 steps (steps 18-30 of the six). No input tells the network which
rhythm a demonstration had, so it learns their mean, and the brief grasp and the lifts' peaks
are flattened: the mean over the six demonstrations of the worse hand's gap comes no closer than
4.7 mm (the window ends at 6). With the rhythm fixed (the demonstrations still differ by the
object's jitter, σ 5 mm, and the waypoints' noise, 2 mm), the same session-1 training gives a
closed-loop training error of 4.6 / 7.3 / 13.1 mm (tasks 1-3; 5.3 / 8.9 / 19.2 with 0.1), the
robot alone [0.67, 0.33, 0.17] instead of [0.17, 0, 0], the experts under replayed gates [0.67,
0.5, 0.33] instead of [0.33, 0, 0], the imagery [0.5, 0.83, 0] instead of [0, 0, 0] (94 CPU s).
The whole book run, 0.1 / 0 (the same code otherwise):

* seed 0: task success after session 3 [0.17, 0, 0.25] / **[0.83, 0, 0.5]**, test positions
  [0, 0, 0.33] / [1, 0, 0.5]; task 1's worse hand reaches the grasp window in 12 of 12 runs
  (misses 0-1 mm; before 1-9 mm in 10 of 12); batch [0.67, 0.17, 0] / [0.58, 0.67, 0.17];
  6 / 7 experts active; the gates' purity 0.672 / 0.699; pantomime / frozen-vision cycles
  3 / 1 and 4 / 2; ``replayed_gates_success`` [0.33, 0, 0] / [1, 0.5, 0.17],
  ``imagined_success`` [0, 0, 0] / [0.33, 0, 0]; claims 6 / 3 of 9; 312 / 337 CPU s.
* seed 1: task success [0, 0, 0] / **[0.75, 0.33, 0.08]**, test positions [1, 0.33, 0.33];
  batch [0, 0, 0.17] / [0.33, 0.25, 0.5]; purity 0.673 / 0.652; pantomime / frozen 4 / 1;
  replayed gates [0.83, 0.33, 0.33]; claims 3 / 3 of 9; 294 / 412 CPU s (at load 5-6).

So on both seeds the robot alone now performs task 1 (0.83 and 0.75 of its 12 runs, 1.0 at the
test positions), and the failures that remain are of a different kind. Task 2 on seed 0: the
hands lift the box 45-78 mm and count three cycles in 5 of 6 runs, but then lift a fourth time
and let go in the air (judged a drop): the robot no longer misses the box, it miscounts. Under
their own replayed gates the experts do task 2 in half the runs, so the higher level's timing of
the release is now the weaker level. Training the final higher level longer on session 3's data
(a probe, seed 0, judged at the training positions without jitter) does not settle it: +800
epochs (9 CPU s) gives task 2 0.5 (drops in 2 of 6 runs), +1600 gives 0 again (all 6 dropped),
tasks 1 and 3 [0.83-1, 0.5] throughout; not adopted. What got worse is the contrast with the
batch baseline, which learns the same single-rhythm data well (task 2 0.67 on seed 0), so the
claims that development beats batch on task 2 and that batch fails it no longer hold there; the
pantomime counts 4 cycles, not 3. We adopt the fixed rhythm for the headline it measures (the
robot's own success, on both seeds) and not for the claims, which fall on seed 0 from 6 to 3;
the numbers with the library's 0.1 are kept below.

*In chapter 05's push world* (#14's ``WorldParams(push_box=True)``, where a hand pressing a free
box slides it and two pressing hands centre it; measured 2026-12-18 with every world of one
process switched to it, not adopted here, as this chapter's world stays the default one): book,
seed 0, timing 0: task success [0.83, 0.33, 0.5], test positions [1, 0.33, 0.83], batch [0.67,
0.83, 0.17], the gates' purity 0.709, 7 experts active, pantomime / frozen-vision cycles 4 / 2,
``replayed_gates_success`` [1, 0.67, 0.5], ``imagined_success`` [0.83, 0.5, 0.33]; 4 of the 9
claims (the 3 above and the gates' purity); 392 CPU s. Task 2 succeeds in 4 of its 12 runs
instead of 0, still far below 0.8 (why it gains was not measured). On seed 1 the push world
gives [0, 0, 0] (default world [0.75, 0.33, 0.08]), test [0, 0, 0], batch [0, 0.17, 0], purity
0.672, pantomime / frozen 2 / 0, replayed gates [0.17, 0.33, 0]; 4 of 9 claims (batch fails,
experts active, frozen vision, σ²); 379 CPU s. There the robot grasps the box in task 1 (4 of
6 runs at the training positions), then lifts it 43-51 mm as in task 2 and lets go in the air;
in task 2 it lifts once and lets go: a confusion of the tasks' sequences, not a miss of the box.
So the push world does not help on both seeds.

**The tutor of sessions 2-3 corrects from the state the arms reached** (adopted 2026-12-18,
:class:`CorrectingTutor`, :data:`TUTOR_CORRECTION` = 1). Our tutor plans every segment from
its own previous command (and the box it sees), so before, in sessions 2-3 it replayed its
open-loop plan whatever the arms did, and the arms went to the mean of the network's and the
plan's targets. As the experts hardly read the posture (their one-step prediction of the hands
after session 1: 11.1 mm, against 7.0 mm for "the arms stay put"), those blended data were the
mean of two open-loop movements and never showed how to recover from the robot's own drift. Now
the tutor adds the gap between where its plan had the arms and where they are. Measured at book
scale (seed 0; the tutor's timing 0.1, before :data:`TUTOR_TIMING`), the same code with the
correction at 0 / 1:

* the blended runs that sessions 2 and 3 re-learn succeed [0.5, 0.17, 0.5] / [1, 0.67, 0.5]
  and [1, 0.17, 0.17] / [1, 1, 0.17] (tasks 1, 2, 3);
* the whole run: 3 / 6 of the 9 claims; task success after session 3 [0.33, 0.08, 0] / [0.17,
  0, 0.25], test positions [0.5, 0, 0] / [0, 0, 0.33]; the batch baseline (which never meets the
  correction) [0.67, 0.17, 0], so development beats batch on task 3 only with the correction;
  pantomime / frozen-vision cycles 2 / 2 against 3 / 1; the gates' purity 0.654 / 0.672 (< 0.7);
  6 experts active in both; ``replayed_gates_success`` [0.17, 0.17, 0] / [0.33, 0, 0],
  ``imagined_success`` [0.33, 0, 0.17] / [0, 0, 0]; 325 / 312 CPU s (13-16 min wall at load
  4-7). 12 runs per task: tasks 1 and 2 lost two successes and one, task 3 gained three.
* seed 1, the same comparison: the blended runs [1, 0.5, 0] / [1, 1, 0.5] (session 2) and
  [1, 0.67, 0.33] / [1, 1, 0.83] (session 3); but 4 / 3 of the 9 claims, the robot alone
  [0, 0, 0] after session 3 with either tutor (batch [0, 0, 0.17]); the gates' purity 0.721 /
  0.673, so with the correction that claim is lost on this seed (243 / 294 CPU s).

So what replicates is that the corrected teaching runs succeed; the gain in claims on seed 0 does
not (kept as the faithful reading of the paper's tutoring, not for its claims).

With the timing at 0.1 the headline still failed: the robot alone did not perform the tasks.
The correction makes the
*teaching data* succeed, not the network precise. Re-learning those successful blended runs
longer does not help either: 1800 instead of 600 epochs in each of sessions 2 and 3 (from the
same session-1 network, a probe outside the experiment, evaluated without the experiment's
jitter) leaves the robot alone at [0.17, 0, 0] after session 3, against [0.17, 0, 0.25] at 600
(not adopted; it would also cost ≈ 150 CPU s more with the batch baseline's equal epochs).

**Where the robot's own runs fail, level by level** (2026-12-18, seed 0, book epochs; the
tutor's timing 0.1):

* *Not the gating.* The experts alone under the gates they themselves chose on the tutor's data
  (:class:`GateReplay`, the higher level bypassed) fail too, far below 0.8: after session 1
  [0.33, 0.17, 0] against [0.17, 0, 0] top-down (the training
  positions, no jitter); after session 3 see ``replayed_gates_success`` above against the
  task success. The experts' movement itself is short: in task 1 the worse hand stops 1-9 mm outside the
  grasp window in 10 of 12 runs; in task 2 the hands reach the window in all 12 but the lifts do
  not repeat three times.
* *No open-loop ceiling.* The session-1 network in motor and visual imagery (every input its own
  prediction after step 0), its arm targets played in the world: [0, 0, 0] (task 1 misses the
  grasp window by 5-26 mm; task 3's imagery grasps the box and lifts it in all 6 runs, a
  confusion with task 2 that the world's vision partly corrects: closed loop 3 of 6 task-3 runs
  grasp). After session 3: ``imagined_success`` above.
* *What is predicted.* The world's position controller has gain 1, so the next sensed joints
  are the commanded targets (largest difference 3e-17 rad in session 1's data): in session 1
  "predict the next sensation" and "predict the command" are the same target. In sessions 2-3
  the network learns the sensed (blended) joints, and the vision in those data is the world's
  head tracking the box the blended arms moved (identical to the world's record): not the
  demonstration's.
* *The arm input in training* (:data:`TRAIN_MIX`): the arms' share of the own prediction at 0.5
  gives a one-step hand error of 7.6 mm (7.0 for "stay put") but success [0, 0, 0] after
  session 1; at 0 (teacher forcing) 8.1 mm and [0, 0, 0], the hands off by up to 40 mm in the
  world; the kept 1 gives [0.17, 0, 0].

Measured earlier on 2026-12-18 (seed 0; probes outside the experiment, nothing adopted; with the
open-loop tutor):

* **The paper's epochs do not fix it.** The developmental network of the paper-scale run
  (50 000 + 10 000 + 10 000 epochs, from its sweep cache), judged in the world as the
  experiment judges it: task success after sessions 1, 2, 3 at the training positions
  [0.08, 0, 0.17], [0.33, 0, 0], [0, 0, 0]; test positions [0, 0, 0.17]. Its one-step hand
  error is now below "stay put" (3.9 against 6.7 mm), and the blended runs of sessions 2 and 3
  succeed ([1, 1, 0.33] and [1, 1, 0.17]), yet alone it fails: in 4 of its 6 task-2 runs the
  hands grasp the box and hold it for 47-55 steps, but stay at the *mean* height of the
  tutor's up-down strokes instead of oscillating (the box rises 0-4 mm). Trained with the
  demonstration's vision as input (:data:`TRAIN_MIX`), the experts predict the strokes from the
  box they see move; in the world the held box moves only when the hands do, so nothing starts
  the oscillation.
* **Closed-loop vision in training does not fix it at book scale either.** The whole book run
  with the vision dims of :data:`TRAIN_MIX` at 1 (the network's own prediction, as in chapter
  05) or 0.5: task success after session 3 [0, 0, 0] and [0.33, 0, 0] (the default: [0.33,
  0.08, 0]); batch [0.33, 0.25, 0.33] and [0.33, 0, 0]; 4 of the 9 claims each (the default:
  3), each gaining a different one (vision at 1: the pantomime; 0.5: the gates' purity). With
  vision at 1 the box is lifted 59-67 mm in 5 of 12 task-2 runs after session 1, but in one or
  two strokes, not three, and the pantomime gives 3 cycles while frozen vision still gives 2; at 0.5 the gates' purity reaches 0.71 and the pantomime 1 cycle. One seed each,
  472 and 483 CPU s; not adopted (task success falls, and one seed cannot carry one claim).
* **What sessions 2-3 re-learn at book scale.** The blended runs themselves often fail: task
  success of the blended trajectories [0.5, 0.17, 0.5] in session 2 and [1, 0.17, 0.17] in
  session 3 (the default run, 493 CPU s). Re-learning them cannot teach task 2, so at this
  budget the developmental scheme has nothing to gain over the batch baseline on task 2.
* **The gates are soft at our σ².** At :data:`SIGMA2` = 1e-4 the largest of the 16 gates
  averages 0.26 (the paper-scale network, steps 30-90 of task 2, in the world and on the
  tutor's data alike): the output is a blend of several experts, not the one-at-a-time
  competition of the paper's Fig. 10. The whole book run at σ² = 2.5e-5 (the sweep's sharpest;
  521 CPU s) opens one gate at a time (largest gate 0.98) and holds 5 of the 9 claims instead
  of 3: the gates' purity (0.76) and the frozen-vision freeze (0 cycles; the pantomime 2) hold
  too, and the blended runs of sessions 2-3 succeed more often ([1, 0.83, 0.17] and [1, 1,
  0]); but the robot alone succeeds in no task (train [0, 0, 0]; batch [0, 0, 0.17]). One
  seed; not adopted this session (a change of σ² needs the σ² sweep, the chapter's prose and
  the paper-scale cache redone with it).

Our choices (the paper is silent; all are module constants): the experts' size
(:data:`N_HIDDEN`), σ² and the error window (:data:`SIGMA2`, :data:`WINDOW`), the higher
level's size, its log code of the errors and the window of its target centred on the step
(:data:`HIGHER_LEAD`), Adam instead of the paper's momentum rule, the
epochs per scale, the steps per run (:data:`T_STEPS`), the judging thresholds and the far
position of the object in the pantomime (:data:`AWAY_XY`).

Random streams: the weights from ``seed``; the tutor's variation of session ``k`` from
``spawn_seeds(seed + 1, 3)[k]``; the test trials from ``seed + 2``.
"""

from __future__ import annotations

import time

import numpy as np

from seqbook import config
from seqbook.experiments import OURS, Result
from seqbook.loop import (
    arm_targets,
    blend,
    cut_sense,
    displace_object,
    humanoid_agent,
    replace_sense,
    tutor_agent,
)
from seqbook.loop import judge_cycles as jc
from seqbook.loop import run as run_loop
from seqbook.nn import Adam, fit, next_step_batch
from seqbook.nn.experts import ExpertHierarchy, GatedExperts, gate_entropy
from seqbook.robots import humanoid as hum
from seqbook.tasks.positions import object_positions

DESCRIPTION = (
    "Chapter 06: 16 CTRNN experts under a slow gating CTRNN — developmental tutoring of a "
    "humanoid, primitives in the gates, pantomime (Tani et al. 2008, exp. 2)"
)

_TANI08 = "Tani, Nishimoto & Paine 2008"

#: the three tasks of experiment 2, in the paper's order (tutor tasks of seqbook.tasks)
TASKS: tuple[str, ...] = ("touch_both", "lift_3x", "alternate_touch_8x")
#: training and test positions (layout ``tani2008_exp2``)
TRAIN_POSITIONS: tuple[str, ...] = ("0", "1", "2", "3", "4", "5")
TEST_POSITIONS: tuple[str, ...] = ("6", "7", "8")
#: steps of every demonstration and run (0.1 s each; the longest task takes about 160)
T_STEPS = 170
#: sizes: 16 experts (paper), hidden units per expert and of the higher level (ours)
N_EXPERTS, N_HIDDEN, N_HIGHER = 16, 10, 24
#: time constants (paper: 5 and 20)
TAU_LOW, TAU_HIGH = 5.0, 20.0
#: σ² of Eq. 8 and the window of the error average (ours; the paper hand-tuned σ²)
SIGMA2, WINDOW = 1e-4, 10
#: how many steps ahead of the step the higher level's target lies
#: (:meth:`~seqbook.nn.experts.ExpertHierarchy.higher_batch`'s ``lead``): its target at step t is
#: the experts' error averaged over a window centred on t (the paper's "time average of the MSE
#: with a fixed time step window" does not say how the window is placed). Our choice,
#: ``WINDOW // 2`` (adopted 2026-12-18, session 12; before 0, the trailing window): the trailing
#: window's gates switch about half a window late, and the higher level learned that lag. In
#: task 2 the lift gate stayed open 5-6 steps into the tutor's 8-step release, and the robot
#: lifted a fourth time and let go in the air; see the module notes
HIGHER_LEAD = WINDOW // 2
#: σ² values of the sweep (ours)
SIGMA_SWEEP = (2.5e-5, 1e-4, 4e-4)
#: share of the network in the blended command of sessions 2-3 (the paper's 50 % gain)
BLEND = 0.5
#: how strongly the tutor of sessions 2-3 corrects from the state the arms actually reached
#: (:class:`CorrectingTutor`): its command is its plan plus ``TUTOR_CORRECTION`` times the gap
#: between where its plan had the arms now and where they are. 0: the tutor replays its
#: open-loop plan, whatever the arms did. Our choice, 1 (a full correction of the gap; the paper's
#: tutor pushes the arms where they went wrong): measured 2026-12-18, see the module notes
TUTOR_CORRECTION = 1.0
#: the tutor's timing variation (``timing`` of :func:`seqbook.tasks.tutor.plan_demonstrations`:
#: the s.d. of each segment's duration as a share of its nominal one; the tutor library's
#: default is 0.1). Our choice, 0: every demonstration keeps the tutor's nominal rhythm, and the
#: demonstrations differ in the object's position (σ 5 mm) and the waypoints (2 mm). With one
#: demonstration per position a random rhythm is not in any input the network reads, so it
#: learns the timings' mean, and a brief event is flattened (task 1's hands are in the grasp
#: window for only 5-6 steps, at steps 18-30 of the six demonstrations). Measured 2026-12-18
#: (book, seed 0, session 1 alone): 0.1 / 0 give the robot alone [0.17, 0, 0] / [0.67, 0.33,
#: 0.17]; see the module notes
TUTOR_TIMING = 0.0
#: share of the own (gated) prediction in the experts' input during training, per dim (ours, as
#: chapter 05 found necessary): the arm joints closed loop — in the world the arm goes where
#: the network predicted it — the head angles read from the data
TRAIN_MIX = np.r_[0.0, 0.0, np.ones(8)]
#: the same in the re-learning of sessions 2-3 (the blended data): the head angles half the
#: data's, half the network's own prediction. Our choice (adopted 2026-12-18, session 13; before
#: :data:`TRAIN_MIX`, the data's vision in every session): in the blended data the box the robot
#: sees is the one the blended arms moved, and with the arms fed back from the network's own
#: prediction the vision is the only input that tells the experts where the arms really are; they
#: learn to follow the seen box, and in the world, where the box they see is the one they lift,
#: that loop lifts higher each session (task 2 at positions 3-5: the hands' peak 55 / 68 / 73 mm
#: above the box's rest after sessions 1 / 2 / 3, the tutor's 58; with the data's vision replayed
#: 58 / 63 / 63). Measured from the same session-1 network (book, seed 0): the robot alone after
#: session 3 succeeds in 15 of the 18 training runs instead of 11; see the module notes
TRAIN_MIX_BLENDED = np.r_[0.5, 0.5, np.ones(8)]
#: Adam's step sizes of the lower level in sessions 1, 2, 3 (smaller when re-learning from the
#: previous weights) and of the higher level (ours)
LR_LOW, LR_HIGH = (0.01, 0.003, 0.003), 0.01
#: an expert counts as active when its gate is the largest on this share of the steps
ACTIVE_SHARE = 0.02
#: where the object is put at step 1 of the pantomime runs: out of the hands' reach [m]
AWAY_XY = (0.36, 0.19)
#: how much more often (share of trials) the developmental robot must succeed than the batch one
BEAT_MARGIN = 0.25
#: hand-height thresholds [m] above the object's resting centre of one up-down cycle
HAND_LOW, HAND_HIGH = 0.02, 0.04

#: epochs per session (lower level, higher level) and of each σ²-sweep network, per scale.
#: quick runs every code path on shortened runs of ``T`` = 60 steps, in which only task 1 (48 of
#: the tutor's steps) can finish; it trains long enough for the robot to do task 1 (our choice,
#: 2026-12-18, session 14; before (6, 2, 2) and (10, 4, 4) epochs, with which no task succeeded
#: and the chapter's success figures were empty at quick)
SCALES = {
    "quick": {
        "low": (800, 200, 200),
        "high": (300, 100, 100),
        "sweep": (4, 4),
        "test_trials": 1,
        "T": 60,
    },
    "book": {
        "low": (2000, 600, 600),
        "high": (800, 400, 400),
        "sweep": (200, 300),
        "test_trials": 2,
        "T": T_STEPS,
    },
    "paper": {
        "low": (50000, 10000, 10000),
        "high": (5000, 5000, 5000),
        "sweep": (20000, 5000),
        "test_trials": 5,
        "T": T_STEPS,
    },
}

#: the metric keys of :func:`run`
METRICS: tuple[str, ...] = (
    "task_success_train",
    "task_success_test",
    "batch_task_success",
    "session_success",
    "n_active_experts",
    "primitive_gate_purity",
    "pantomime_cycles_task2",
    "frozen_vision_cycles_task2",
    "sigma_sweep",
    "teacher_success",
    "blended_success",
    "replayed_gates_success",
    "imagined_success",
    "release_gate_overhang",
    "lift_amplitude_task2",
    "train_error",
    "gate_entropy",
    "n_epochs_low",
    "n_epochs_high",
    "sigma2",
    "seconds",
)

#: the claim ids of :func:`run`, in table order
CLAIMS: tuple[str, ...] = (
    "all_tasks_after_session3",
    "generalises_to_test_positions",
    "development_beats_batch",
    "batch_fails_tasks_2_3",
    "several_experts_active",
    "gates_follow_primitives",
    "pantomime_reproduces_cycles",
    "frozen_vision_freezes",
    "sigma_controls_sharpness",
)


# ---------------------------------------------------------------------------------------------
# the model
# ---------------------------------------------------------------------------------------------
def make_model(seed: int = 0, *, sigma2: float = SIGMA2, n_experts: int = N_EXPERTS):
    """The two levels: ``GatedExperts(10, N_HIDDEN, 10)`` × ``n_experts`` under a CTRNN of
    ``N_HIGHER`` units (τ = 20) reading the error code, vision and a 3-D task vector."""
    rng = config.rng(seed)
    low = GatedExperts(
        10, N_HIDDEN, 10, n_experts=n_experts, tau=TAU_LOW, sigma2=sigma2, window=WINDOW, rng=rng
    )
    return ExpertHierarchy(
        low, n_higher=N_HIGHER, n_task=len(TASKS), vision=(0, 1), tau_higher=TAU_HIGH, rng=rng
    )


def train_levels(
    model: ExpertHierarchy,
    sense: np.ndarray,
    task: np.ndarray,
    epochs_low: int,
    epochs_high: int,
    *,
    lr_low: float = LR_LOW[0],
    mix=TRAIN_MIX,
    progress: bool = False,
    desc: str = "",
) -> dict:
    """The lower level first, then the higher one on the lower level's errors (§4.1).

    Both start from the model's current weights (sessions 2-3 re-learn from the previous ones).

    Parameters
    ----------
    model : ExpertHierarchy
    sense : ndarray, shape (N, T + 1, 10)
        Teaching sequences (next-step prediction).
    task : ndarray of int, shape (N,)
    epochs_low, epochs_high : int
    mix : ndarray (10,)
        The experts' input mix in training (:data:`TRAIN_MIX`; sessions 2-3:
        :data:`TRAIN_MIX_BLENDED`).

    Returns
    -------
    dict
        ``"low"`` and ``"high"`` loss histories.
    """
    batch = next_step_batch(sense)
    with config.one_blas_thread():
        h_low = fit(
            model.lower,
            batch,
            Adam(lr_low),
            epochs_low,
            progress=progress,
            desc=f"{desc} experts",
            loss_kwargs={"mix": np.asarray(mix, float), "feedback_grad": "paper"},
        )
        hb = model.higher_batch(sense, task, lead=HIGHER_LEAD)
        h_high = fit(
            model.higher,
            hb,
            Adam(LR_HIGH),
            epochs_high,
            loss_kwargs={"mix": model.higher_mix()},
            progress=progress,
            desc=f"{desc} gating net",
        )
    return {"low": h_low, "high": h_high}


# ---------------------------------------------------------------------------------------------
# teaching and acting in the world
# ---------------------------------------------------------------------------------------------
def _positions(names) -> np.ndarray:
    return object_positions("tani2008_exp2", names)[1]


def act(model, task_idx, object_xy, *, T: int = T_STEPS, hooks=(), record_states: bool = True):
    """The hierarchy acting in a batch of humanoid worlds: top-down gates, the predicted arm
    joints as the position controller's targets.

    Parameters
    ----------
    model : ExpertHierarchy
    task_idx : int or ndarray (B,)
    object_xy : ndarray (B, 2) or (2,)
    T : int
    hooks : sequence of seqbook.loop hooks
    record_states : bool
        Record the state (``ep.agent["state.gates"]`` the gate openings, ...).

    Returns
    -------
    seqbook.loop.Episode
    """
    xy = np.atleast_2d(np.asarray(object_xy, dtype=float))
    idx = np.broadcast_to(np.asarray(task_idx), (xy.shape[0],)).astype(int)
    B = max(xy.shape[0], idx.size)
    xy = np.broadcast_to(xy, (B, 2))
    agent = humanoid_agent(model, index=idx, record_states=record_states)
    with config.one_blas_thread():
        return run_loop(agent, hum.HumanoidWorld(B, object_xy=xy), T, hooks=hooks)


class CorrectingTutor:
    """The scripted tutor of sessions 2-3, correcting from the state the arms reached.

    Its plan (:class:`seqbook.loop.TutorAgent`) is the same as in session 1; at every step its
    command is ``plan_t + gain (plan_{t-1} - q_t)``: the target it plans for the step, plus
    ``gain`` times the gap between where its plan had the arms now and where the world's arms
    are (clipped to the joint limits). Blended with the network (:func:`seqbook.loop.blend`),
    the arms are pulled back where the robot drifted: with ``gain = 1`` and the network's share
    ``w``, a gap left after a step is not carried into the next one, only this step's own
    deviation ``w (network - plan)`` remains. ``gain = 0``: the open-loop plan.

    It records what the tutor agent records, with ``targets`` its corrected command.
    """

    def __init__(self, tutor, gain: float = TUTOR_CORRECTION):
        self.tutor, self.gain, self.name = tutor, float(gain), tutor.name
        self.label_names = tutor.label_names

    def reset(self, world) -> None:
        self.tutor.reset(world)
        self.world = world
        self._plan_now = world.q.copy()

    def act(self, t: int, sensation: np.ndarray) -> np.ndarray:
        plan = np.asarray(self.tutor.act(t, sensation), float)
        gap = self._plan_now - self.world.q
        self._plan_now = plan.copy()
        lo, hi = hum.ARM_LIMITS[:, 0], hum.ARM_LIMITS[:, 1]
        self.targets = np.clip(plan + self.gain * gap, lo, hi)
        return self.targets

    def record(self) -> dict:
        return {**self.tutor.record(), "targets": self.targets}


def teaching_session(model, seed: int, *, positions=TRAIN_POSITIONS, T: int = T_STEPS) -> dict:
    """One tutoring session through the loop: every task at every position, one batched world
    per task. ``model=None``: passive guidance (the tutor alone, session 1); otherwise the
    command is ``(1 - BLEND) tutor + BLEND network`` (sessions 2-3), the tutor correcting from
    the state the arms reached (:class:`CorrectingTutor`, :data:`TUTOR_CORRECTION`).

    Returns
    -------
    dict
        ``sense`` (N, T + 1, 10) what the robot sensed (N = tasks × positions, task-major),
        ``task`` (N,), ``labels`` (N, T) the tutor's primitive index (analysis only),
        ``label_names`` (per task), ``q`` (N, T + 1, 10) head and arm joints, ``obj_pos``,
        ``success`` (N,) the task judged in the world, ``tutor_q`` (N, T, 8) the tutor's part.
    """
    xy = _positions(positions)
    n = xy.shape[0]
    seeds = config.spawn_seeds(seed, len(TASKS))
    parts = []
    for k, task in enumerate(TASKS):
        tutor, world = tutor_agent(task, n, config.rng(seeds[k]), object_xy=xy, timing=TUTOR_TIMING)
        if model is None:
            agent = tutor
        else:
            net = humanoid_agent(model, index=np.full(n, k), name="network")
            tutor = CorrectingTutor(tutor, TUTOR_CORRECTION)
            agent = blend(net, tutor, 1.0 - BLEND)  # weight = the tutor's share
        with config.one_blas_thread():
            ep = run_loop(agent, world, T, record=("world", "agent"))
        pre = "" if model is None else "b."
        parts.append(
            {
                "sense": ep.sensation,
                "labels": np.asarray(ep.agent[pre + "label"]),
                "q": np.concatenate([ep.world["head"], ep.world["q"]], -1),
                "obj_pos": ep.world["obj_pos"],
                "success": jc.task_success(ep, task),
                "tutor_q": np.asarray(ep.agent[pre + "targets"]),
            }
        )
    out = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    out["task"] = np.repeat(np.arange(len(TASKS)), n)
    return out


def evaluate(
    model,
    positions,
    rng: np.random.Generator,
    trials: int = 1,
    sigma: float = 0.002,
    *,
    T: int = T_STEPS,
) -> dict:
    """Every task at every position (``trials`` jittered trials each) in one batched world.

    Returns
    -------
    dict
        ``success`` (n_tasks,) the fraction judged successful, ``episode``, ``task`` (B,).
    """
    xy = np.repeat(_positions(positions), trials, axis=0)
    xy = xy + sigma * np.clip(rng.standard_normal(xy.shape), -2.5, 2.5)
    k = xy.shape[0]
    task = np.repeat(np.arange(len(TASKS)), k)
    ep = act(model, task, np.tile(xy, (len(TASKS), 1)), T=T)
    ok = np.zeros(task.size, bool)
    for i, name in enumerate(TASKS):
        rows = task == i
        ok[rows] = jc.task_success(_rows(ep, rows), name)
    return {
        "success": np.array([ok[task == i].mean() for i in range(len(TASKS))]),
        "ok": ok,
        "episode": ep,
        "task": task,
    }


def _rows(ep, rows):
    """An episode restricted to some robots (for the judges)."""
    from seqbook.loop import Episode

    def sel(d):
        return {k: np.asarray(v)[rows] for k, v in d.items()}

    return Episode(
        sensation=ep.sensation[rows],
        commands=ep.commands[rows],
        events=sel(ep.events),
        world=sel(ep.world),
        agent={},
        hooks={},
        final={},
        sense_names=ep.sense_names,
    )


def hand_cycles(ep) -> np.ndarray:
    """Up–down cycles of the hands (their mean height above the object's resting centre at the
    start: rise above ``HAND_HIGH``, fall below ``HAND_LOW``), counted from the world, (B,)."""
    hands = np.asarray(ep.world["hands"])[..., 2].mean(axis=-1)  # (B, T + 1)
    z0 = np.asarray(ep.world["obj_pos"])[:, :1, 2]
    return hum.count_cycles(hands - z0, HAND_LOW, HAND_HIGH, axis=1)


def FreezeVision(values, *, start: int = 1, dims=(0, 1)):  # noqa: N802 (a hook, named as one)
    """The vision dims of the sensation held at fixed values from ``start`` on (the paper's
    control: "the inputs were fixed as if the object were constantly positioned in the
    center"); :func:`seqbook.loop.replace_sense`."""
    return replace_sense(values, dims=dims, start=start)


def ReplayVision(vision, *, start: int = 1, dims=(0, 1)):  # noqa: N802 (a hook, named as one)
    """The vision dims of the sensation replaced, step by step, by a record (B, T + 1, 2) from
    ``start`` on: the robot acts in the world but sees what a teaching run saw (a diagnostic: it
    opens the loop through vision, in which the box the robot moves is what it sees);
    :func:`seqbook.loop.replace_sense`."""
    vision = np.asarray(vision, float)
    if vision.ndim != 3:
        raise ValueError(f"vision must be a record (B, T, {len(dims)}), got {vision.shape}")
    return replace_sense(vision, dims=dims, start=start)


#: task 2's three lift-and-put-down cycles in the tutor's clock (:data:`TUTOR_TIMING` 0): cycle
#: ``c`` spans steps ``LIFT_WINDOWS[c]`` (the tutor's lifts start at step 24, 20 steps a cycle,
#: widened by 2 steps each side for a robot a little out of step)
LIFT_WINDOWS: tuple[tuple[int, int], ...] = tuple((22 + 20 * c, 44 + 20 * c) for c in range(3))


def lift_peaks(hands: np.ndarray, rest_z) -> np.ndarray:
    """The hands' peak height in each of task 2's cycles (:data:`LIFT_WINDOWS`), their mean
    height above ``rest_z`` (the object's resting centre) [m], shape (B, 3).

    Parameters
    ----------
    hands : ndarray (B, T + 1, 2, 3)
        Hand positions (``ep.world["hands"]``, or :func:`seqbook.robots.humanoid.fk_hands` of a
        prediction).
    rest_z : float or ndarray (B,)
    """
    h = np.asarray(hands)[..., 2].mean(-1) - np.asarray(rest_z, float).reshape(-1, 1)
    if h.shape[1] < LIFT_WINDOWS[-1][1]:
        raise ValueError(f"runs of {h.shape[1]} steps end before the third cycle")
    return np.stack([h[:, a:b].max(1) for a, b in LIFT_WINDOWS], 1)


def lift_amplitudes(model, data, *, T: int = T_STEPS, mix=TRAIN_MIX_BLENDED) -> dict:
    """Where task 2's movement size goes wrong, level by level (training positions of
    ``data``): the hands' mean peak height above the box's resting centre over the three cycles
    (:func:`lift_peaks`) [m], per run (B,).

    * ``"data"``: the teaching data (what was learned);
    * ``"teacher_forced"``: the lower level's one-step prediction reading the data;
    * ``"closed_loop"``: its prediction as in training (the input ``mix``, by default that of
      sessions 2-3, :data:`TRAIN_MIX_BLENDED`; the data's gates);
    * ``"robot"``: the robot alone in the world (top-down gates);
    * ``"robot_data_vision"``: the same, seeing the data's vision (:class:`ReplayVision`);
    * ``"robot_box"``: how high the robot alone lifted the box (its peak over the cycles).
    """
    rows = np.asarray(data["task"]) == 1
    s = np.asarray(data["sense"])[rows]
    obj = np.asarray(data["obj_pos"])[rows]
    z0 = obj[:, 0, 2]
    low = model.lower
    tf = low.forward(s[:, :-1], targets=s[:, 1:])
    cl = low.forward(s[:, :-1], mix=np.asarray(mix, float), gates=tf["gates"])

    def fk(x):
        return hum.fk_hands(hum.unscale_joints(np.asarray(x))[..., 2:])

    def with_start(y):  # a prediction of steps 1..T, with the data's step 0
        return np.concatenate([fk(s[:, :1]), fk(y)], 1)

    ep = act(model, 1, obj[:, 0, :2], T=T)
    epv = act(model, 1, obj[:, 0, :2], T=T, hooks=[ReplayVision(s[:, :, :2])])
    oz = np.asarray(ep.world["obj_pos"])[:, :, 2]
    box = np.stack([(oz[:, a:b] - oz[:, :1]).max(1) for a, b in LIFT_WINDOWS], 1)
    out = {
        "data": lift_peaks(fk(s), z0),
        "teacher_forced": lift_peaks(with_start(tf["y"]), z0),
        "closed_loop": lift_peaks(with_start(cl["y"]), z0),
        "robot": lift_peaks(ep.world["hands"], z0),
        "robot_data_vision": lift_peaks(epv.world["hands"], z0),
    }
    out = {k: v.mean(1) for k, v in out.items()}
    out["robot_box"] = box.mean(1)
    return out


def centre_vision() -> np.ndarray:
    """The head angles (scaled) looking at a box resting at the centre of the training grid."""
    xy = _positions(TRAIN_POSITIONS).mean(axis=0)
    return hum.HumanoidWorld(1, object_xy=xy).sense()[0, :2]


def pantomime(model, *, frozen: bool = False, position: str = "2", T: int = T_STEPS):
    """Task 2 without the object: at step 1 the object is put out of reach (:data:`AWAY_XY`);
    the vision input is the network's own prediction from step 1 on (``frozen=False``: the
    pantomime, per-dim mix 1 on the head angles) or frozen at :func:`centre_vision`
    (``frozen=True``). Returns the episode."""
    xy = _positions([position])
    hooks = [displace_object(1, to=AWAY_XY)]
    hooks.append(FreezeVision(centre_vision()) if frozen else cut_sense("vision", start=1))
    return act(model, 1, xy, T=T, hooks=hooks)


# ---------------------------------------------------------------------------------------------
# analysis
# ---------------------------------------------------------------------------------------------
def primitive_purity(gates: np.ndarray, labels: np.ndarray, task: np.ndarray) -> float:
    """Share of the steps of each (task, primitive) whose dominant gate is the one most often
    dominant for that primitive (the tutor's labels; pooled over all primitives)."""
    win = np.asarray(gates).argmax(-1)  # (N, T)
    key = np.asarray(task)[:, None] * 1000 + np.asarray(labels)
    correct = 0
    for k in np.unique(key):
        w = win[key == k]
        correct += np.bincount(w).max()
    return float(correct / win.size)


def active_experts(gates: np.ndarray, share: float = ACTIVE_SHARE) -> int:
    """Experts whose gate is the largest on at least ``share`` of the steps."""
    g = np.asarray(gates)
    counts = np.bincount(g.argmax(-1).ravel(), minlength=g.shape[-1])
    return int((counts >= share * counts.sum()).sum())


def joint_speed(q: np.ndarray) -> np.ndarray:
    """Arm speed per step: the norm of the change of the 8 arm joints [rad / step], (..., T)."""
    q = np.asarray(q)
    return np.linalg.norm(np.diff(q[..., 2:], axis=-2), axis=-1)


def hand_face_gaps(q, obj_pos):
    """Signed gap [m] of each hand's surface to its side face of the box (left hand: the +y
    face; negative: pressed in), and the hands' positions relative to the box centre.

    Returns
    -------
    gap : ndarray (B, T + 1, 2)
    rel : ndarray (B, T + 1, 2, 3)
    """
    w = hum.HumanoidWorld(1)
    hands = hum.fk_hands(np.asarray(q)[..., 2:])  # (B, T + 1, 2, 3)
    rel = hands - np.asarray(obj_pos)[:, :, None, :]
    return hum._SIDE * rel[..., 1] - (w.half_extent[1] + w.p.hand_radius), rel


def touch_gaps(q, obj_pos) -> np.ndarray:
    """Each hand's surface distance to the box [m], as the world's touch test measures it
    (the hand sphere's distance to the box, minus its radius; 0 or less: in contact), shape
    (B, T + 1, 2). The world counts a touch when it is at most ``touch_tol`` (5 mm).

    Parameters
    ----------
    q : ndarray (B, T + 1, 10)
        Head and arm joints of the run.
    obj_pos : ndarray (B, T + 1, 3)
    """
    w = hum.HumanoidWorld(1)
    rel = hum.fk_hands(np.asarray(q)[..., 2:]) - np.asarray(obj_pos)[:, :, None, :]
    outside = np.maximum(np.abs(rel) - w.half_extent, 0.0)
    return np.linalg.norm(outside, axis=-1) - w.p.hand_radius


def grasp_window_miss(q, obj_pos) -> np.ndarray:
    """How far the hands stay from a graspable pose, from the world's record, (B,) [m].

    At every step, each hand's distance outside the world's grasp window (the signed gap to
    its side face of the box in ``[-hand_radius / 2, grasp_tol]``, and within the face along
    x and z, as :class:`~seqbook.robots.humanoid.HumanoidWorld` checks it); the worse hand
    counts; the result is the smallest such distance over the run (0: the hands were, at some
    step, where the world grasps).

    Parameters
    ----------
    q : ndarray (B, T + 1, 10)
        Head and arm joints of the run (``ep.world["head"]``, ``ep.world["q"]``).
    obj_pos : ndarray (B, T + 1, 3)
    """
    w = hum.HumanoidWorld(1)
    he, r, tol = w.half_extent, w.p.hand_radius, w.p.grasp_tol
    gap, rel = hand_face_gaps(q, obj_pos)
    out = np.maximum(np.maximum(gap - tol, -0.5 * r - gap), 0.0)
    out = np.maximum(out, np.maximum(np.abs(rel[..., 0]) - he[0] - tol, 0.0))
    out = np.maximum(out, np.maximum(np.abs(rel[..., 2]) - he[2] - tol, 0.0))
    return out.max(axis=-1).min(axis=-1)


def gate_overhang(gates: np.ndarray, labels: np.ndarray, segment: int) -> np.ndarray:
    """Steps the dominant gate of the step before a tutor's segment stays dominant into it.

    For each run: the segment ``segment`` (an index into the task's chain of primitives, the
    tutor's ``labels``) starts at step ``t0``; the gate dominant at ``t0 - 1`` keeps being the
    dominant one for this many steps from ``t0`` on (0: the gates switch exactly at the
    tutor's boundary). The robot's own runs have no labels; with one tutor rhythm
    (:data:`TUTOR_TIMING` 0) a teaching run's labels are their clock.

    Parameters
    ----------
    gates : ndarray (B, T, E)
    labels : ndarray (B, T) or (T,)
        The tutor's segment index per step.
    segment : int

    Returns
    -------
    ndarray of int, shape (B,)
    """
    win = np.asarray(gates).argmax(-1)
    lab = np.broadcast_to(np.asarray(labels), win.shape)
    out = np.zeros(win.shape[0], int)
    for b in range(win.shape[0]):
        starts = np.flatnonzero(lab[b] == segment)
        if starts.size == 0 or starts[0] == 0:
            raise ValueError(f"run {b}: segment {segment} missing or at step 0")
        t0 = starts[0]
        same = win[b, t0:] == win[b, t0 - 1]
        out[b] = int(np.argmin(same)) if not same.all() else same.size
    return out


#: the segment of task 2 (``lift_3x``) where the hands let go: approach, grasp, 3 × (lift,
#: put_down), *release*, home (:data:`seqbook.tasks.primitives.TASKS`)
RELEASE_SEGMENT_TASK2 = 8


class GateReplay:
    """The experts alone, their gates replayed step by step from a record (B, T, E) instead of
    opened by the higher level: an agent for the humanoid world (a diagnostic that separates
    the two levels)."""

    name = "gate_replay"

    def __init__(self, lower: GatedExperts, gates: np.ndarray):
        self.lower, self.gates = lower, np.asarray(gates, float)

    def reset(self, world) -> None:
        if world.B != self.gates.shape[0]:
            raise ValueError(f"{self.gates.shape[0]} gate records for B={world.B} robots")
        self.state = self.lower.initial_state(B=world.B)

    def act(self, t: int, sensation: np.ndarray) -> np.ndarray:
        g = self.gates[:, min(t, self.gates.shape[1] - 1)]
        y, self.state = self.lower.step(sensation, self.state, gates=g)
        return arm_targets(y[:, 2:])


def level_diagnostics(model, data, *, T: int = T_STEPS) -> dict:
    """Where the robot's own runs fail, level by level, in the world (per task, the teaching
    data's object positions).

    * ``"replayed_gates"``: the experts alone, under the gates they chose on the teaching data
      (posterior gates, replayed by step): if these runs fail too, the higher level's gating is
      not what is missing;
    * ``"imagined"``: the whole hierarchy in motor and visual imagery (every input its own
      prediction after step 0), its arm targets played in the world: the network's own plan,
      without the world's feedback.

    Returns
    -------
    dict
        Each a list of the task's success share, in task order.
    """
    post = model.lower.errors(data["sense"])["gates"]
    xy = np.asarray(data["obj_pos"])[:, 0, :2]
    out = {"replayed_gates": [], "imagined": []}
    for k, task in enumerate(TASKS):
        rows = np.asarray(data["task"]) == k
        world = hum.HumanoidWorld(int(rows.sum()), object_xy=xy[rows])
        with config.one_blas_thread():
            ep = run_loop(GateReplay(model.lower, post[rows]), world, T)
        out["replayed_gates"].append(float(jc.task_success(ep, task).mean()))
        ep = act(model, k, xy[rows], T=T, hooks=[cut_sense(np.arange(model.n_in), start=1)])
        out["imagined"].append(float(jc.task_success(ep, task).mean()))
    return out


def one_step_hand_errors(model, sense) -> dict:
    """One-step prediction errors of the lower level on teaching data, as hand positions [m].

    The experts read the data (posterior gates, as in training); each prediction of the arm
    joints is turned into the hands' positions (forward kinematics) and compared with where
    the hands were at the next step. For scale: ``"copy"`` predicts that the arms stay where
    they are.

    Returns
    -------
    dict
        Means over all steps of the worse hand's error: ``"gated"`` (the gated prediction),
        ``"best_expert"`` (the best expert of each step), ``"copy"``.
    """
    s = np.asarray(sense, float)
    out = model.lower.forward(s[:, :-1], targets=s[:, 1:])

    def hands(x):
        return hum.fk_hands(hum.unscale_joints(x)[..., 2:])

    target = hands(s[:, 1:])  # (B, T, 2, 3)
    gated = np.linalg.norm(hands(out["y"]) - target, axis=-1).max(-1)
    each = np.linalg.norm(hands(out["y_experts"]) - target[:, :, None], axis=-1).max(-1)
    copy = np.linalg.norm(hands(s[:, :-1]) - target, axis=-1).max(-1)
    return {
        "gated": float(gated.mean()),
        "best_expert": float(each.min(-1).mean()),
        "copy": float(copy.mean()),
    }


# ---------------------------------------------------------------------------------------------
# the experiment
# ---------------------------------------------------------------------------------------------
def _add_claims(res: Result) -> None:
    M = res.metrics
    tr, te, ba = (
        np.array(M[k]) for k in ("task_success_train", "task_success_test", "batch_task_success")
    )
    res.add_claim(
        "After three tutoring sessions the robot performs all three tasks at the trained "
        "positions (judged in the world)",
        "all three 'nearly perfectly' by the 3rd session",
        [round(float(v), 2) for v in tr],
        bool(np.all(tr >= 0.8)),
        id="all_tasks_after_session3",
        source=f"{_TANI08}, §4.3, Fig. 10",
        criterion="task_success_train >= 0.8 for each task",
    )
    res.add_claim(
        "The tasks generalise to untrained object positions",
        "'even for untrained positions of the object' (6, 7)",
        [round(float(v), 2) for v in te],
        bool(np.all(te >= 0.8)),
        id="generalises_to_test_positions",
        source=f"{_TANI08}, §4.3, Fig. 9",
        criterion="task_success_test >= 0.8 for each task (positions 6, 7, 8)",
    )
    res.add_claim(
        "The developmental scheme beats one batch training with the same epochs on task 2 or 3",
        "one-shot batch training failed on tasks 2 and 3",
        {
            "developmental": [round(float(v), 2) for v in tr[1:]],
            "batch": [round(float(v), 2) for v in ba[1:]],
        },
        bool(tr[1] >= ba[1] + BEAT_MARGIN or tr[2] >= ba[2] + BEAT_MARGIN),
        id="development_beats_batch",
        source=f"{_TANI08}, §4.3; §6 (developmental tutoring)",
        criterion=f"task_success_train >= batch_task_success + {BEAT_MARGIN} on task 2 or on "
        "task 3 (one seed; 0.25 = 3 of the 12 trials of a task)",
    )
    res.add_claim(
        "Without the developmental scheme tasks 2 and 3 fail",
        "tasks 2 and 3 fail",
        [round(float(v), 2) for v in ba],
        bool(ba[1] < 0.5 and ba[2] < 0.5),
        id="batch_fails_tasks_2_3",
        source=f"{_TANI08}, §4.3",
        criterion="batch_task_success < 0.5 on tasks 2 and 3",
    )
    res.add_claim(
        "Several experts share the work (local representations of primitives)",
        "gates 0, 1, 3, 10, 11, 13, 15 open in Fig. 10 (7 of 16)",
        M["n_active_experts"],
        bool(M["n_active_experts"] >= 3),
        id="several_experts_active",
        source=f"{_TANI08}, §4.3, Fig. 10",
        criterion=f"n_active_experts >= 3 (dominant on >= {ACTIVE_SHARE:.0%} of the steps)",
    )
    res.add_claim(
        "The gates segment the sensory-motor flow into the tutor's primitives",
        "ApB, Li, Hm, ApL, Tch each encoded by one gate",
        round(float(M["primitive_gate_purity"]), 3),
        bool(M["primitive_gate_purity"] >= 0.7),
        id="gates_follow_primitives",
        source=f"{_TANI08}, §4.3, Fig. 10",
        criterion="primitive_gate_purity >= 0.7 (tutor's labels, never a network input)",
    )
    res.add_claim(
        "Pantomime: with vision imagined after step 0 the 3 up-down cycles of task 2 appear",
        "the cyclic movement of bringing the object up and down is well imitated",
        int(M["pantomime_cycles_task2"]),
        bool(M["pantomime_cycles_task2"] == 3),
        id="pantomime_reproduces_cycles",
        source=f"{_TANI08}, §4.3 (pantomime)",
        criterion="hand cycles counted in the world == 3",
    )
    res.add_claim(
        "With vision frozen instead the movement freezes after the grasp",
        "the motor movement was frozen after the object was grasped",
        int(M["frozen_vision_cycles_task2"]),
        bool(
            M["frozen_vision_cycles_task2"] < M["pantomime_cycles_task2"]
            and M["frozen_vision_cycles_task2"] <= 1
        ),
        id="frozen_vision_freezes",
        source=f"{_TANI08}, §4.3 (pantomime)",
        criterion="frozen-vision hand cycles <= 1 and fewer than the pantomime's",
    )
    ent = [s["gate_entropy"] for s in M["sigma_sweep"]]
    res.add_claim(
        "A larger σ² opens the gates less selectively (higher gate entropy)",
        "σ² has to be hand-tuned (no numbers)",
        [round(float(e), 3) for e in ent],
        bool(ent[0] < ent[1] < ent[2]),
        id="sigma_controls_sharpness",
        source=OURS,
        criterion="gate entropy increases with σ² over the sweep",
    )


# ---------------------------------------------------------------------------------------------
# the trainings, one sweep
# ---------------------------------------------------------------------------------------------
#: the trainings of :func:`run`, each one task of its sweep: the developmental scheme (three
#: sessions), the batch baseline, and one network per σ² of :data:`SIGMA_SWEEP`
TRAININGS: tuple[str, ...] = ("developmental", "batch") + tuple(
    f"sigma2={s2:g}" for s2 in SIGMA_SWEEP
)


def training_tasks(scale: str, seed: int) -> list[dict]:
    """The sweep's tasks at ``scale``: one :func:`train_model` call per training of
    :data:`TRAININGS` (what a ``cache_dir`` holds)."""
    scale = config.check_scale(scale)
    return [dict(training=name, scale=scale, seed=int(seed)) for name in TRAININGS]


def train_model(training: str, scale: str, seed: int, *, progress: bool = False) -> dict:
    """One training of :data:`TRAININGS` at ``scale`` (one task of :func:`run`'s sweep).

    ``"developmental"``: the three tutoring sessions, each re-learned from the previous weights;
    ``"batch"``: a fresh network on the session-1 data with the same total epochs;
    ``"sigma2=…"``: a fresh network with that σ² on the session-1 data (the sweep's epochs).

    Returns ``{"checkpoints", "histories", "teach", "seconds", "cpu_seconds"}``: the model's
    checkpoint (``{"arrays", "meta"}``) and loss histories after each session (one for the
    others), the sessions' teaching data (the developmental training only), and the task's own
    clocks (:func:`seqbook.config.clocked`). ``progress`` shows the epoch bars (only for a run in
    this process; a sweep never passes it).
    """
    if training not in TRAININGS:
        raise ValueError(f"training must be one of {list(TRAININGS)}, got {training!r}")
    S = SCALES[config.check_scale(scale)]
    T = S["T"]
    session_seeds = config.spawn_seeds(seed + 1, 3)
    checkpoints, histories, teach = [], [], []

    def keep(model, h):
        arrays, meta = model.to_checkpoint()
        checkpoints.append({"arrays": arrays, "meta": meta})
        histories.append(h)

    with config.clocked() as clock:
        if training == "developmental":
            model = make_model(seed)
            for k in range(3):
                data = teaching_session(None if k == 0 else model, session_seeds[k], T=T)
                teach.append(data)
                h = train_levels(model, data["sense"], data["task"], S["low"][k], S["high"][k],
                                 lr_low=LR_LOW[k], mix=TRAIN_MIX if k == 0 else TRAIN_MIX_BLENDED,
                                 progress=progress, desc=f"session {k + 1}")  # fmt: skip
                keep(model, h)
        else:
            data = teaching_session(None, session_seeds[0], T=T)
            if training == "batch":
                model, epochs, desc = make_model(seed), (sum(S["low"]), sum(S["high"])), "batch"
            else:
                s2 = SIGMA_SWEEP[TRAININGS.index(training) - 2]
                model, epochs, desc = make_model(seed, sigma2=s2), S["sweep"], f"σ²={s2:g}"
            keep(model, train_levels(model, data["sense"], data["task"], *epochs, mix=TRAIN_MIX,
                                     progress=progress, desc=desc))  # fmt: skip
    return {"checkpoints": checkpoints, "histories": histories, "teach": teach, **clock}


def _model(checkpoint: dict) -> ExpertHierarchy:
    return ExpertHierarchy.from_checkpoint(checkpoint["arrays"], checkpoint["meta"])


def run(
    scale: str = "book",
    seed: int = 0,
    progress: bool = True,
    *,
    jobs: int = 1,
    scheduler=None,
    cache_dir=None,
) -> Result:
    """Developmental tutoring in 3 sessions vs one batch training; analyses; claims.

    The five trainings (:data:`TRAININGS`) are one :func:`seqbook.parallel.sweep` of
    :func:`train_model` (``jobs`` processes, or a Dask ``scheduler``; ``cache_dir`` keeps every
    finished training, so an interrupted ``paper`` run resumes from the command line). With one
    job, no scheduler and no cache they run in this process under their epoch bars. Everything
    after (every judgement in the world) runs in this process; the result does not depend on
    ``jobs``.

    Parameters
    ----------
    scale : {"quick", "book", "paper"}
    seed : int
    progress : bool
    jobs, scheduler, cache_dir
        See :func:`seqbook.parallel.sweep`.

    Returns
    -------
    Result
    """
    scale = config.check_scale(scale)
    S = SCALES[scale]
    T = S["T"]
    t0 = time.perf_counter()
    tasks = training_tasks(scale, seed)
    if jobs == 1 and scheduler is None and cache_dir is None:
        trained = [train_model(**t, progress=progress) for t in tasks]
    else:
        from seqbook.parallel import sweep

        trained = sweep(train_model, tasks, n_jobs=jobs, scheduler=scheduler,
                        cache_dir=cache_dir, progress=progress,
                        desc="tani2008_experts: training")  # fmt: skip
    outs = dict(zip(TRAININGS, trained, strict=True))
    res = Result()
    A = res.arrays
    session_success, blended_success, histories = [], [], []
    vel_teach, vel_robot, teach_data = [], [], []
    eval_rng = config.rng(seed + 2)
    dev = outs["developmental"]
    for k in range(3):
        data = dev["teach"][k]
        teach_data.append(data)
        if k > 0:
            blended_success.append(
                [float(data["success"][data["task"] == i].mean()) for i in range(len(TASKS))]
            )
        histories.append(dev["histories"][k])
        model = _model(dev["checkpoints"][k])
        ev = evaluate(model, TRAIN_POSITIONS, eval_rng, T=T)
        session_success.append(ev["success"].tolist())
        # the velocity profiles of task 1 at position 0 (Fig. 13): teaching and generated
        vel_teach.append(joint_speed(data["q"][0]))
        q_gen = np.concatenate([ev["episode"].world["head"], ev["episode"].world["q"]], -1)
        vel_robot.append(joint_speed(q_gen[0]))
        A[f"session{k + 1}_gates"] = np.asarray(ev["episode"].agent["state.gates"])[
            [0, 8, 14]
        ]  # task 1 pos 0, task 2 pos 2, task 3 pos 2
        A[f"session{k + 1}_sense"] = ev["episode"].sensation[[0, 8, 14]]
    final = evaluate(model, TRAIN_POSITIONS, eval_rng, trials=S["test_trials"], T=T)
    test = evaluate(model, TEST_POSITIONS, eval_rng, trials=S["test_trials"], T=T)
    gates_gen = np.asarray(final["episode"].agent["state.gates"])
    # the primitives in the gates: posterior gates of the final experts on session 3's data
    d3 = teach_data[-1]
    post = model.lower.errors(d3["sense"])
    purity = primitive_purity(post["gates"], d3["labels"], d3["task"])
    levels = level_diagnostics(model, d3, T=T)
    # how long the gate of the last put-down stays open into the tutor's release (task 2)
    r2, f2 = d3["task"] == 1, final["task"] == 1
    overhang = {}
    if (d3["labels"][r2] == RELEASE_SEGMENT_TASK2).any(axis=1).all():  # not in quick's short runs
        overhang = {
            "posterior": gate_overhang(post["gates"][r2], d3["labels"][r2], RELEASE_SEGMENT_TASK2),
            "robot": gate_overhang(gates_gen[f2], d3["labels"][r2][0], RELEASE_SEGMENT_TASK2),
        }
        overhang = {k: v.tolist() for k, v in overhang.items()}
    # task 2's movement size, level by level, in mm (positions 0-5 of session 3's data)
    amplitude = {}
    if T >= LIFT_WINDOWS[-1][1]:  # not in quick's short runs
        amplitude = {
            k: np.round(1000 * v, 1).tolist() for k, v in lift_amplitudes(model, d3, T=T).items()
        }

    # the baseline: a fresh network, session-1 data only, the same total epochs
    base = _model(outs["batch"]["checkpoints"][0])
    batch = evaluate(base, TRAIN_POSITIONS, eval_rng, trials=S["test_trials"], T=T)

    # pantomime and frozen vision (task 2)
    ep_p = pantomime(model, T=T)
    ep_f = pantomime(model, frozen=True, T=T)

    # the σ² sweep (batch training on session-1 data, our addition)
    sweep = []
    for s2, name in zip(SIGMA_SWEEP, TRAININGS[2:], strict=True):
        m = _model(outs[name]["checkpoints"][0])
        g = m.lower.errors(teach_data[0]["sense"])["gates"]
        ev = evaluate(m, TRAIN_POSITIONS, eval_rng, T=T)
        sweep.append(
            {"sigma2": s2, "gate_entropy": gate_entropy(g), "success": float(ev["success"].mean())}
        )

    res.metrics.update(
        task_success_train=final["success"].tolist(),
        task_success_test=test["success"].tolist(),
        batch_task_success=batch["success"].tolist(),
        session_success=session_success,
        n_active_experts=active_experts(gates_gen),
        primitive_gate_purity=purity,
        pantomime_cycles_task2=int(hand_cycles(ep_p)[0]),
        frozen_vision_cycles_task2=int(hand_cycles(ep_f)[0]),
        sigma_sweep=sweep,
        teacher_success=float(teach_data[0]["success"].mean()),
        replayed_gates_success=levels["replayed_gates"],
        imagined_success=levels["imagined"],
        release_gate_overhang=overhang,
        lift_amplitude_task2=amplitude,
        blended_success=blended_success,
        train_error=float((post["errors"] * post["gates"]).sum(-1).mean()),
        gate_entropy=gate_entropy(post["gates"]),
        n_epochs_low=int(sum(S["low"])),
        n_epochs_high=int(sum(S["high"])),
        sigma2=SIGMA2,
        seconds=round(time.perf_counter() - t0, 1),
    )
    A["train_seconds"] = np.array([outs[k]["seconds"] for k in TRAININGS])
    A["train_cpu_seconds"] = np.array([outs[k]["cpu_seconds"] for k in TRAININGS])
    # arrays for the figures
    n_pos = len(TRAIN_POSITIONS) * S["test_trials"]
    i2 = n_pos + 2 * S["test_trials"]  # task 2 at position 2 (its first trial)
    A.update(
        vel_teach=np.stack(vel_teach),
        vel_robot=np.stack(vel_robot),
        history_low=np.concatenate([h["low"] for h in histories]),
        history_high=np.concatenate([h["high"] for h in histories]),
        session_bounds=np.cumsum([len(h["low"]) for h in histories]),
        final_gates=gates_gen,
        final_sense=final["episode"].sensation,
        final_task=final["task"],
        final_q=np.concatenate([final["episode"].world["head"], final["episode"].world["q"]], -1),
        final_obj=np.asarray(final["episode"].world["obj_pos"]),
        final_ok=final["ok"],
        posterior_gates=post["gates"],
        teach_labels=d3["labels"],
        teach_task=d3["task"],
        teach_sense=d3["sense"],
        teach_q=d3["q"],
        teach_obj=d3["obj_pos"],
        pantomime_sense=ep_p.sensation[0],
        pantomime_hands=np.asarray(ep_p.world["hands"])[0],
        pantomime_gates=np.asarray(ep_p.agent["state.gates"])[0],
        pantomime_pred=np.asarray(ep_p.agent["y"])[0],
        frozen_sense=ep_f.sensation[0],
        frozen_hands=np.asarray(ep_f.world["hands"])[0],
        frozen_gates=np.asarray(ep_f.agent["state.gates"])[0],
        object_rest_z=np.asarray(ep_p.world["obj_pos"])[0, 0, 2],
        world_task2_hands=np.asarray(final["episode"].world["hands"])[i2],
        final_trials=np.array(S["test_trials"]),
        batch_ok=batch["ok"],
    )
    for name, arr in model.params.items():
        A[f"net_{name}"] = np.array(arr)
    A["net_code0"] = model.code0.copy()
    _add_claims(res)
    return res


def trained_model(res: Result) -> ExpertHierarchy:
    """The developmentally trained model of a :func:`run` result, rebuilt from its arrays."""
    model = make_model(0, sigma2=float(res.metrics["sigma2"]))
    for name, arr in model.params.items():
        arr[...] = res.arrays[f"net_{name}"]
    model.code0[...] = res.arrays["net_code0"]
    return model
