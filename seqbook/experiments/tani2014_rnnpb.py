"""Chapter 08: intentions as parametric bias — the RNNPB ball play of Tani (2014, §II-A, §III-A).

An ``RNNPB(11, 50, 70, 2)`` learns two ball plays of the humanoid tutor from its 11-D perception
(the scaled ball position and the 8 scaled arm joints, ``HumanoidEnv(sense="ball")``):

* play 1, ``ROLL``: ``ball_ready`` then ``roll_left``/``roll_right`` six times (six left↔right
  cycles, the ball rolling between the hands);
* play 2, ``LIFT``: ``approach``, ``grasp``, ``lift``, ``drop_ball`` six times (grasp the ball at
  the centre, lift it, let it fall).

As in the paper, each play is one demonstration of six cycles with its own PB vector ``σ(ρ)``,
learned with the weights by BPTT. (Two demonstrations sharing one PB start from the same state
but strike the ball at different steps, as the tutor's timing varies; no deterministic network
predicts both, and with two the training error stalled near 0.007, most of it at the onsets of
strokes.) Then, all judged in the simulated world:

1. **generation** — the network acts from each learned PB in closed loop through the world (it
   senses the world, its predicted joints are the arm targets) and the world's events over the
   play's demonstrated length say what it did: rolls are counted from ``cross`` events (the ball
   crossing the centre line), lift-drops from ``grasp`` and ``land`` events;
2. **recognition** — new demonstrations (another seed) are classified by PB regression from
   vision only (the three ball dims count; the joints come from the network's own prediction);
3. **the switch** (Fig. 4) — the robot plays play 1 from its PB while an
   :class:`~seqbook.nn.OnlinePBRegressor` updates the PB from the ball's prediction error (50
   passes over a 30-step window at every step) and the robot acts on the regressor's prediction;
   at step ``PERTURB_AT`` the ball is moved toward the centre line (``PERTURBATION``: since
   session 12 placed on it at rest; until then ``NUDGE`` = 3 cm toward it, the ball stopped). A
   switch is PB nearer play 1's at the perturbation, nearer play 2's at the end *and* a grasp in
   the world after it; the
   same run without the nudge must keep rolling (``kept_rolling``: no switch, no grasp, at least
   two rolls); ``window_sweep`` repeats the nudge for three window lengths (our addition);
   ``dead_band_switch`` runs both with the regressor's dead band at the level of the robot's own
   play (session 13: measured, not adopted).

The world's hands (our choice: ``PALM``). With the humanoid's spherical hands, play 1 cannot be
reproduced by any robot that replays joint angles: a sphere pushes the ball along the line of the
two centres, so a stroke a few millimetres off the ball's centre line sends it sideways, the
other hand catches it off-centre, and the error grows with every roll. The tutor rolls only
because it re-aligns its hands with the ball's true position before every stroke. Its own joint
commands, replayed with the ball 2 mm further forward, make 1 crossing instead of 11
(:func:`replay_rolls`). Every ball world here therefore gives the hands flat palms of half-width
``PALM`` = 2 cm (``WorldParams(palm=...)``, a QRIO-sized hand): a ball met within the palm is
pushed straight along y, and the same commands roll the ball with it moved by 1 cm in any
direction. Play 2 is unaffected (the grasp was already tolerant).

The table's rolling friction (our choice: ``MU_ROLL`` = 0.005; session 9, issue #17). The
paper says nothing of the ball or the table. Until session 9 the ball world used the default
``WorldParams.mu_roll`` = 0.03 (a deceleration of 0.29 m/s², a soft ball on cloth), and on
that table the roll needs the tutor's hand speed: :func:`slowed_rolls` replays the tutor's own
play-1 commands played slower (:func:`stretch`, the same hand path) and counts the crossings.
With friction 0.03 (seeds 0-3, the tutor 11, 11, 11, 12): played 1.5 times slower 1, 1, 6, 2;
2 times slower 0, 0, 0, 1; 3 times slower 0, 0, 0, 1. With 0.01: 11, 11, 11, 12 up to 2 times
slower, 1, 1, 1, 2 at 3 times. With 0.005 (a hard ball on a hard table, 0.05 m/s²): 11, 11,
11, 12 up to 3 times slower, 2, 1, 1, 2 at 4 times. The network's closed-loop stroke is about
3 times slower than the flick (below), so on the old table no network stroke could roll the
ball, whatever it learned; that was the "stroke too slow" of the earlier sessions. The
tutor's demonstrations are unchanged in what they do (11 crossings in play 1; 6 grasps and 6
lands in play 2, seeds 0-3, at every friction above): the catching hand stops the ball, so a
lower friction does not make the ball overrun it. The controller was checked at the same
time: the joints sensed at step t + 1 are exactly the targets of step t (gain 1; in the
demonstration the largest difference is 3e-16 rad), so the network's predicted joints are
what the robot reaches, with no lag between what the tutor commanded and what the network
learns (``tests/test_tani2014_rnnpb.py``). With sphere hands the lower friction makes the
tutor's own play fail (3 crossings, the longer rolls drift sideways), which the palms
(``PALM``) prevent: with palms the commands roll 11 times with the ball 1 cm off, as before.
Everything in this docstring measured before session 9 (the carrying stroke, the medium
stroke, the on-robot corrections, the runs of the two paragraphs on the switch and the
``paper`` run) was measured on the default table (friction 0.03); the chapter's numbers of
session 9 are in the paragraph "Measured on the table of ``MU_ROLL``" below.

The tutor's stroke: a measured alternative, not adopted (``CARRY_STROKE``, ``ROLL_CARRY``).
The paper's tutor rolled the ball "by gently pushing it" and gives no speed; the primitives'
default roll (used here) is a flick: the pusher moves 5 cm in 0.3 s (about three control steps)
and the ball rolls on to the other hand by itself, which the network's slow closed-loop stroke
does not reproduce (below). So we built a stroke a network can follow: ``roll_left`` /
``roll_right`` with ``depth`` = 12 cm, ``push`` = 1 s, ``gap`` = 1.5 cm (parameters of the
primitives; their defaults are the flick): the pusher stays on the ball for about ten steps and
carries it across the centre line, stopping 1.5 cm before the catching hand, into which the
ball rolls on. Crossing then depends on how far the hand moves, not on how fast. With the tutor
in ``WORLD`` (``tests/test_primitives_ball.py`` and a 20-seed check) it makes 11 crossings in
every demonstration, as the flick does (the first stroke starts on the centre line); its
commands replayed with the ball moved by up to 1 cm along x or y still make 11 (once 12), as
the flick's do; the ball moves at most about 2.2 cm in a step instead of 3.1. The gap is not
free: stopping 2 cm short leaves the ball short of the catching hand and the tutor made 2-4
crossings in 20 demonstrations; stopping 1 cm short in 0.8 s failed (0 crossings) in 1 of 20
(at 0.5 cm we saw the ball jam between the two hands). Play 1 grows from 158 to 245 steps
(play 2 has 232).

Trained on it with the ``book`` schedule (seed 0, ``play_data(1, 0, plays={"roll":
ROLL_CARRY, "lift": LIFT})``; 6.5 min of CPU for the training), the network *can* roll the
ball: handed over from the tutor after 1, 3 or 6 of its rolls (``primed_rolls(...,
roll=ROLL_CARRY)``) it adds 2, 1 and 2 crossings of its own (the flick's network: none).
But it does not start play 1 from its PB (0 crossings from step 0), and it loses play 2 (no
grasp in the world), the teacher-forced RMSE is 0.0129 (flick: 0.0048) and the closed-loop arm
RMSE 0.026 (play 1) and 0.017 (play 2) (flick: 0.0085, 0.0061). The whole experiment run
so (``run("book")`` with ``ROLL`` and ``primed_rolls`` switched to the carrying stroke; 5.2
min of CPU, 10 min of wall time at a load average of 2-4) holds 1 of 6 claims instead of 2:
PB separation 4.8, recognition 5/6 (below 0.9), no switch, no rolling control (the robot
crossed the centre line once in 200 steps and never grasped), ``window_sweep`` = [None,
None, None]. The stages tell where: after
the 10 000 teacher-forced epochs the RMSE was 0.0047 with a closed-loop arm RMSE of 0.11 and
0.15; the half-fed-back stages (``ARM_BETA``) raised the closed-loop error to 0.16 and the
RMSE to 0.0083 (loss spikes to 0.03), and only the fully fed-back stage brought the
closed-loop error down, to about 0.02, while the teacher-forced error rose. Continuing the
10 000-epoch network instead with 16 000 fully fed-back epochs (step 1e-4, clipped) reached
0.020 and 0.013 after 12 000 epochs, then a loss spike raised them to 0.024 and 0.030, and the
robot rolled nothing from step 0 and grasped once. Neither schedule gives a network that plays both
plays in the world, so the flick stays the default and the carrying stroke is documented as
what it is: a stroke that the network can reproduce once the play is under way, with a
training that does not yet hold both plays in closed loop.

The carrying stroke without the half-fed-back stages (measured, not adopted; seed 0). The
book schedule's 10 000 teacher-forced epochs, then the arms fed back wholly (``CLIP``) for
8 000 epochs at step 1e-4 and 4 000 at 3e-5, judged in the world every 2 000 epochs: the
closed-loop arm RMSE falls steadily (0.11 and 0.15 before; 0.036 and 0.031 after 2 000
epochs, 0.028 and 0.023 after 6 000, 0.020 and 0.014 after 12 000; teacher-forced RMSE
0.0094), yet at none of the six checkpoints does the robot regenerate a play from its PB
(from ξ1 0 or 1 crossing of 11, from ξ2 no grasp), and its own rolls once primed
(``primed_extra_rolls``) fall from [0, 6, 3, 6] after 2 000 epochs to [0, 0, 1, 0]. A smaller
closed-loop error in training does not make the play in the world. Feeding the ball back too
(all 11 inputs the own prediction, 6 000 epochs from the same 10 000-epoch network) left the
fully fed-back RMSE near 0.05, with 0-1 crossings from ξ1 and 1-2 grasps from ξ2.

The cause, measured (:func:`seen_ball_generation`, on that 22 000-epoch network): the same
closed loop from ξ1, in the world of play 1's demonstration, but with the network seeing the
demonstration's ball (its training condition) instead of the world's, crosses the centre line 10
times (the tutor 11; play 1 would be matched); seeing the world's ball, its hands come to rest
in one posture by about step 35 (the tutor's first crossing is at step 45), the ball never
moves, and it crosses 0 times. The network has learned to move its arms in step with the ball it
sees (in the demonstrations the ball is always there to see, and in a carried stroke it moves
with the hand), and in the world the ball moves only when the arms move it, so nothing starts
the play. On that network play 2 is short of precision too: seeing the demonstration's ball its
hands still never grasp (closed-loop arm RMSE 0.014 on play 2; a grasp needs both hands within a
surface gap of 6 mm of the ball, ``WorldParams.grasp_tol``). A direct remedy for the first
cause, tried and not adopted: 6 000 fed-back epochs (step 1e-4) from the same 10 000-epoch
network with Gaussian noise of s.d. 0.05 (scaled, about 2.5 cm) on the seen ball, drawn afresh
every 10 epochs, so that the exact ball cannot time the arms. It weakened the tie (seeing the
demonstration's ball the robot now crosses 2 times, not 10) without giving arms that make the
play themselves: from ξ1 0-1 crossing in the world, from ξ2 no grasp, ``primed_extra_rolls`` =
[0, 0, 0, 0] after 6 000 epochs. The whole experiment run with the carrying stroke and no
half-fed-back stage, on the book budget (``run("book")`` with ``ROLL_CARRY`` and the stages (2
000, 0.01), (4 000, 0.003), (4 000, 0.001), (12 000, 1e-4, 1, ``CLIP``), (4 000, 3e-5, 1,
``CLIP``), 26 000 epochs; 5.4 min of CPU, 16.6 min of wall time at a load average of 5-6) holds
1 of 6 claims: teacher-forced RMSE 0.0093, closed-loop arm RMSE 0.017 and 0.013, PB separation
2.0, recognition 4/6, neither play regenerated, ``primed_extra_rolls`` [0, 1, 1, 0], no switch,
no rolling control, ``window_sweep`` [None, None, None]. Its ``seen_ball_generation`` is the
clearest statement of the cause: seeing the demonstration's ball the robot crosses the centre
line 11 times (the tutor 11) and grasps and lands 5 times each (the tutor 6), so both plays
would be matched; seeing the world's ball, 0 crossings and 2 grasps. The network has both plays,
but as responses to the ball it sees, not as movements it makes itself. Continuing that network
for 4 000 epochs (step 1e-4, clipped) with the ball inputs half its own prediction and half the
demonstration's did not loosen the tie: seeing the demonstration's ball still 11 crossings, the
world's still 0 (closed-loop arm RMSE 0.0176 and 0.0145).

Training on the states the robot reaches (DAgger-style; measured, not adopted). The
paper's robot was taught by a human guiding it, so its data came from the robot's own
states; ours come from a tutor who never errs, and the robot in closed loop soon reaches
states no demonstration showed. :func:`dagger` tries the remedy of imitation learning
(DAgger, Ross et al. 2011): run the trained network from each learned PB in the world (the
ball jittered by 5 mm, ``config.rng(seed + 100 + r)`` in round ``r``), hand the world over to
the tutor at each step of ``HANDOVERS`` (15, 40, 70, 100, 130, 160), and let the tutor
continue the play from the state actually reached (:func:`recovery_chain`: play 1 from
``ball_ready`` with the pusher on the centre's side of the ball, play 2 from ``approach``, a
held ball dropped first; every segment planned from where the ball and the hands really
are). Each such run is a training sequence whose robot steps are inputs only (no loss) and
whose targets from the hand-over on are the tutor's (:func:`corrections`); the 12 of a round
join the demonstrations and the earlier rounds', and training continues (up to three rounds
of 2 000 Adam epochs, ``DAGGER_MEASURED``; the variants below). The tutor does recover from the robot's states (from
the flick's network: 12, 12, 12, 10, 6 and 3 crossings after the six hand-overs within the
232 steps; 6, 5, 4, 3, 3 and 2 grasps). Measured at ``book`` (seed 0) from the book schedule's
network (teacher-forced RMSE 0.0048, closed-loop arm RMSE 0.0085 and 0.0061, play 2
regenerated, play 1 not), no variant made play 1 roll, and those correcting both plays lost
play 2 on the way:

* arms fed back (``beta`` 1), step 1e-4, clipped (``DAGGER_MEASURED``): after the first
  round the closed-loop arm RMSE on the demonstrations rose to 0.013 and 0.011, the robot
  crossed the centre line 0 times from ξ1 and grasped once from ξ2 (6 before); seeing the
  demonstration's ball, 0 crossings and 1 grasp (stopped there);
* the same at step 3e-4: 0.013 and 0.010 after one round, 0.016 and 0.014 after two; 0
  crossings, 1 then 0 grasps;
* on the carrying stroke's network (``ROLL_CARRY``, the corrections with the carrying
  stroke; before: 0 crossings and 2 grasps in the world, 11 and 5 seeing the demonstration's
  ball), arms fed back at 1e-4: 0, 0 and 0 crossings from ξ1 after rounds 1-3 (1, 0, 0 grasps
  from ξ2), and seeing the demonstration's ball still 10 crossings after two rounds: the tie to
  the seen ball did not loosen; after the third round nothing was played in either condition
  (closed-loop arm RMSE 0.026 and 0.025);
* the same network teacher-forced on the corrections (``beta`` 0, 3e-4): the loss on them fell
  to 4e-5, but the closed-loop arm RMSE rose to 0.18 and 0.16 and the robot played nothing.
* corrections of play 1 only, the play the robot fails (``corrections(plays=(0,))``, 6 a
  round), with play 2's demonstration weighted as much as all of play 1's sequences, arms fed
  back, 1e-4, on the flick's network: play 2 kept (6, 4 and 5 grasps after rounds 1-3;
  closed-loop arm RMSE 0.012, 0.012, 0.014 on play 1 and 0.007 on play 2), play 1 never rolled
  (0 crossings from ξ1, ``primed_extra_rolls`` [0, 0, 0, 0] after every round). Handed over
  from the tutor after 40, 60 or 100 steps its fastest hand moved 0.5, 1.1 and 0.8 cm in a step
  (before the rounds 0.6, 1.3 and 0.8; the tutor's stroke 3.3 cm): the corrections did not make
  the stroke faster, and a slow stroke does not roll the ball (above).
* a medium stroke, then the same corrections of play 1 only. The tutor's roll with ``depth``
  8 cm, ``push`` 0.6 s, ``gap`` 2 cm (between the flick and ``CARRY_STROKE``) makes 11
  crossings in each of 8 demonstrations. Trained on it with the book schedule (seed 0, 265 s of
  CPU): teacher-forced RMSE 0.0046, closed-loop arm RMSE 0.0087 and 0.0083, play 2 regenerated
  (6 grasps, 6 lands), play 1 not (0 crossings), but seeing the demonstration's ball 11
  crossings (``primed_extra_rolls`` [0, 0, 2, 1]): the carrying stroke's tie to the seen ball.
  Three rounds of play-1 corrections (with this stroke, weighted as above, 1e-4) kept play 2
  (6, 6, 6 grasps) and left the tie as it was: 0 crossings from ξ1 in the world after every
  round, 10 seeing the demonstration's ball, ``primed_extra_rolls`` [0, 1, 2, 1] at the end.

The measured cause at this budget: with the arms fed back the network does not fit the
corrections (the training loss over demonstrations and corrections ended each round of 2 000
epochs at 0.0007-0.0010 on the flick's network and 0.0013-0.0015 on the carrying stroke's, an
RMSE of 0.027-0.039, where the same error on the demonstrations alone had been 0.0085 and
0.0061, and 0.017 and 0.013), and what it learns of them costs it
the precision play 2 needed (grasps need both hands within 6 mm of the ball); teacher-forced
it fits them and loses the closed loop altogether. Rounds of the size that would fit them
exceed the book budget (an epoch over the third round's 38 sequences costs about 0.04 s of
CPU, five times one over the two demonstrations). So the default has no on-robot rounds
(``NO_DAGGER``), and :func:`dagger` stays as the measured tool.

Training (our choices where the paper is silent). Adam in stages of falling step size. In the
first half the network reads the demonstration at every step (teacher forcing); then its 8 arm
inputs are ``ARM_BETA`` = 0.5 of its own prediction and half the demonstration
(:func:`arm_mix`), and in a last stage (``book``: 6 000 epochs at step size 1e-4) they are its
own prediction entirely (``beta = 1``, the exact BPTT gradient through the fed-back arms, its
norm clipped at ``CLIP`` = 1). The reason: in the world the sensed joints *are* the targets it
predicted one step earlier (the position controller follows them with gain 1), so the arms of
a robot in closed loop run on the network's own predictions, and only the last stage trains
that condition. The ball inputs always come from the demonstration, as they come from the
world. (Without the clip the first epochs at ``beta = 1`` raised the loss; with it the
closed-loop arm error (both plays) fell from 0.016 to 0.0074 in 4 000 epochs, measured on
the earlier 20 000-epoch network.) ``train_rmse`` is the teacher-forced RMSE of the final
network (the paper's training error); ``closed_loop_arm_rmse`` (per play) the same error with
the arms fed back. ``book`` and ``paper`` train the published 50 000 epochs (``PAPER_SCHEDULE``;
its last stage, 10 000 epochs, with the arms fed back); until session 10 ``book`` trained 26 000
(``BOOK_SCHEDULE_26K``), and the paragraphs below say which numbers are of which.

Measured on the table of ``MU_ROLL`` (session 9, 2026-12-18; seed 0, ``book`` of 26 000 epochs
and a single neutral recognition start, both since replaced; 191 s of CPU,
8.5 min of wall time at a load average of 4-7): 2 of 6 claims, as before. Teacher-forced RMSE
0.0051, closed-loop arm RMSE 0.0082 (play 1) and 0.0059 (play 2), PB separation 5.7,
recognition 6/6, play 2 regenerated (6 grasps, 5 lands), play 1 not (0 crossings). What
changed is the diagnosis. Handed over from the tutor (``primed_extra_rolls``) the network now
adds rolls of its own, [0, 1, 2, 2] (on the old table [0, 0, 0, 0]), and then stops with the
ball lying mid-table, short of the catching hand; its fastest hand step after the hand-overs
is 0.7-1.7 cm (the tutor's 3.3). And :func:`seen_ball_generation` gives rolls [0, 11], grasps
[6, 5]: seeing the demonstration's ball the flick's network plays play 1 (11 crossings, the
tutor 11), seeing the world's it does not. So, with the table no longer the limit, the flick's
network shows the tie to the seen ball found earlier with the carrying stroke: its arms move in
step with the ball it sees, and the world's ball moves only as fast as the arms push it. In
the switching runs (with and without the nudge, identical) the robot acting on the regressor's
predictions never touches the ball (its right hand stops 3 mm short), the ball lies on the
centre line for all 200 steps, so the nudge toward the centre moves it by 0, no roll and no
grasp happen, and neither the switch nor ``kept_rolling`` holds; the PB stays nearer ξ1 in 85 %
of the steps and at the end. ``watched_roll_nearer_1`` = 0.94 (leaning toward ξ2 for at most 3
steps), ``window_sweep`` [None, None, None]. Measured there and not adopted: three rounds of
play-1 corrections (:func:`corrections` with ``plays=(0,)``, play 2's demonstration weighted as
all of play 1's sequences, 2 000 epochs each, step 1e-4, arms fed back, clipped; 170 s of CPU):
play 2 kept (5, 6, 6 grasps), 0 crossings from ξ1 after every round, ``primed_extra_rolls``
[0, 0, 1, 1], [0, 0, 1, 1], [0, 0, 0, 1], and seeing the demonstration's ball 0 crossings
from round 1 on (11 before): the corrections cost the network even the tie. Feeding the ball
back as well (all 11 inputs the own prediction, step 1e-4, clipped, from the book network):
after 2 000, 4 000 and 6 000 epochs play 2 lost (0 grasps), 1, 1 and 0 crossings from ξ1, the
fully fed-back RMSE 0.031, 0.032, 0.10 (stopped there).
Training the arms on the ball their own strokes produce (measured, not adopted; 78 s of
CPU): three rounds, each running the network from each learned PB in its play's
demonstration world, recording the world's ball, and adding that run as a sequence whose ball
inputs are the world's and whose targets are the demonstration's arms (ball targets weighted
0), then 2 000 epochs (step 1e-4, arms fed back, clipped) over the demonstrations and all such
sequences. It did not fit them (loss 2e-4 to 5e-4, an arm RMSE near 0.02), play 1 still
crossed 0 times from ξ1 in every round, ``primed_extra_rolls`` [0, 1, 1, 1], [0, 1, 1, 1],
[0, 0, 1, 0], seeing the demonstration's ball 11, 0 and 0 crossings, play 2 matched in the
world only after round 3 (5, 3 and 7 grasps after rounds 1-3), teacher-forced RMSE up to
0.012. Why the first stroke fails, step by step in play 1's world (seed 0): the network's
right hand reaches the ball a step early and pushes it slowly (to y = 0.7 cm by step 16,
where the tutor's hand waits against it), and seeing the ball move it goes on as after a
stroke, pulling the hand back (y -3.9, -4.1, -5.3 cm at steps 16, 19, 22) while the tutor's
hand flicks (-4.5 to -1.0 cm). The ball stops at y = 3.4 cm, short of the catching hand
(6.3), a state no demonstration shows.
Noise on the seen ball (s.d. 0.05 scaled, redrawn every 10 epochs; 4 000 fed-back epochs at
1e-4, clipped, from the book network; 34 s of CPU; measured on the carrying stroke's network
before, now on the flick's on this table): play 2 kept (6 grasps, 5 lands), 0 crossings from
ξ1, ``primed_extra_rolls`` [0, 0, 1, 0], and seeing the demonstration's ball 0 crossings (11
before): the tie goes, and no stroke of the network's own takes its place (closed-loop arm
RMSE 0.014 and 0.016, teacher-forced 0.011). Not adopted.

``book`` with the paper's 50 000 epochs, first measured in session 10 (2026-12-18; seed 0, 310
CPU s, with one neutral recognition start): 1 of 6 claims where the 26 000-epoch ``book`` held
2. The network is the ``paper`` run's (the same RMSE 0.0064, closed-loop arm RMSE 0.0071 and
0.0081, play 2 regenerated, play 1 not, ``primed_extra_rolls`` [12, 11, 9, 7],
``seen_ball_generation`` rolls [9, 11]); PB separation 5.4, ``watched_roll_nearer_1`` 0.96, no
switch, ``window_sweep`` [None, None, None]; but recognition fell to 5 of 6: the search for the
fourth of ``book``'s new demonstrations (``play_data(3, 10)``, a lift) stayed near its start PB
(0.5, 0.5), at (0.485, 0.457), 0.273 from ξ1 and 0.281 from ξ2, its vision error 0.000521 ->
0.000513 (the other five fall to 0.00003-0.00016), the same after 150, 500 and 1 000 search
steps: a flat start, not a short search. ``paper``'s ten new demonstrations held 10 of 10, but
one of its lifts stopped at (0.514, 0.486), as near the start. Hence ``REC_STARTS`` (session
11): from (0.5, 0.5), ξ1 and ξ2, keeping per demonstration the PB of the lowest vision error,
the stuck lift goes to (0.291, 0.493), error 0.000235 from ξ2's start, and the near-start lift
of ``paper`` to (0.378, 0.545), error 0.000331; from ξ1 alone 5 of 6 and 10 of
10, from ξ2 alone 4 of 6 and 8 of 10 (measured in session 10 on the same network).

``book`` since session 11 (2026-12-18; seed 0; ``PAPER_SCHEDULE``, ``REC_STARTS`` and the fixed
:class:`~seqbook.nn.OnlinePBRegressor` (below); from the command line ``reproduce tani2014_rnnpb
--scale book``: 398 CPU s by ``/usr/bin/time``, 18.7 min of wall time at a load average of about
6; before the regressor's fix 366 CPU s, the same claims): 2 of 6 claims, as the 26 000-epoch
``book`` held, on a network that plays far more of play 1. Teacher-forced RMSE 0.0064 (paper
< 0.0003), closed-loop arm RMSE 0.0071 and 0.0081, PB separation 7.99 (26 000 epochs: 5.7),
recognition 6 of 6 (kept starts: ξ1 for the three rolls' searches, ξ2, 0.5 and ξ2 for the
lifts'), play 2 regenerated (6 grasps, 5 lands), play 1 not, but only by the criterion's
margin: the robot's own strokes carry the ball across the centre line 9 times where the
demonstration does 11 (26 000 epochs: 0); over 200 steps from ξ1 it crosses 12 times and never
grasps. ``primed_extra_rolls`` [12, 11, 9, 7] (26 000: [0, 1, 2, 2]), ``seen_ball_generation``
rolls [9, 11], grasps [6, 6]; ``watched_roll_nearer_1`` 1.00 (0.96 before the fix); no switch,
the unperturbed run does not keep rolling, ``window_sweep`` [None, None, None].

Where play 1's missing crossings are (session 12, the same network): in the world none is
missing; the robot rolls slower. Generated from ξ1 for 260 steps it crosses at steps 36, 50, 63,
78, 92, 107, 120, 135, 149, 164, 179, ... (16 crossings, no grasp), every stroke sending the ball
to the other hand; the tutor's demonstration crosses at 35, 46, 59, 70, 82, 94, 106, 118, 130,
142, 154. The first crossings agree (36 / 35), then a roll takes 14.1 steps on average (13-15
over the first nine, later up to 17) against the tutor's 11.9 (11-13), so the demonstration's 161 steps hold 9 of the robot's
crossings and its 10th and 11th come at steps 164 and 179. The robot's strokes reach 1.5-2.2 cm
per step at their fastest (the tutor's 1.7-3.3), so the ball, pushed at the hand's speed,
rolls slower. Play 1 is judged over its demonstrated length (the issue's protocol), and the
open choices that set the ball's speed (``MU_ROLL``, ``PALM``) were fixed by the tutor's world
in session 9, so nothing is changed for it: adjusting them now would be choosing by the claim.

Why there is still no switch (measured session 11 on that network, ``book``'s switching
settings: 200 steps, the nudge of 3 cm at step 60, window 30, 50 passes, Adam at 0.05, from
ξ1 = (0.44, 0.19); ξ2 = (0.26, 0.62)). First a bug, found and fixed on the way: once its window
was full, :class:`~seqbook.nn.OnlinePBRegressor` restarted the sliding window from the context
of the observation one step older than the window's first, so even with a PB that could not
move its prediction drifted from the network's own run (by up to 0.05 per unit); a first
version of this paragraph, measured with it, is superseded. With the fix: (1) Does the PB move
at all? Too much, and before the nudge: the runs with and without the nudge are the same up to
step 60, the PB nearer ξ2 in 40 % of steps 0-59 and at (0.21, 0.57) at step 59, so the verdict's
"nearer ξ1 at the nudge" fails; the robot acting on it first crosses at step 63-67 (on a fixed
ξ1: step 36) and grasps at 72-73 in both runs. The drift is the optimiser's: in the first 20
steps the window's vision error is about 1e-5 and its gradient in ρ about 9e-6, and Adam
normalises each step, so 50 passes at 0.05 move ρ up to 2.5 per step on that noise. (2) Does the
vision error rise at the nudge, and does play 2's PB explain the nudged ball? On a PB held at ξ1
(a regressor that cannot move, so the robot plays as in generation: 12 crossings in 200 steps,
no grasp, with or without the nudge) the window's vision error under ξ1 doubles after the nudge
(steps 61-69: 129-133e-6, without the nudge 66e-6), but under ξ2 it is higher still at every
step after it (61-64: 334e-6 against 129e-6; 65-69: 371 / 133; 70-79: 311 / 141; 80-99: 292 /
95), and the same for a nudge at step 45 or 75 (ξ2 lower in 0 % of the steps after it; only
during the first strokes, steps 20-39, in 20 %). The robot absorbs the nudge and rolls on. So a
regression that descends this error has no reason to go to ξ2: in our world the nudged ball is
not what play 2 predicts. (3) The regressor's settings (the paper leaves step and optimiser
open; nudged / not nudged): Adam at 0.005 25 / 12 crossings, grasps at 173 / 131, the PB ends
nearer ξ1 / ξ2 (the unperturbed run "switches", the nudged one does not); Adam at 0.001 18 / 17
crossings, no grasp, ending nearer ξ1 (the control holds, no switch); plain gradient descent,
the paper's rule, at ε = 1 12 / 8 crossings, no grasp, the PB stays at ξ1; at 5 2 / 12, no grasp;
at 20 grasps at 79 and 98 / none, ending nearer ξ1 in both; at 100 2 / 12 crossings, a grasp at
78 and the PB nearer ξ2 in 81 % of the steps after the nudge and at the end (the verdict's
switch) / grasps at 142, 147 and 149 (no control). Calibrated instead on recorded
demonstrations (the online regressor from ξ1 watching ``book``'s new demonstrations; share of
steps nearer the right PB, rolls / lifts): Adam 0.05 0.99 / 0.85, 0.005 1.00 / 0.85, 0.001 1.00
/ 0.74; gradient descent at 0.3-3 1.00 / 0.00 (it never recognises a lift), 10 1.00 / 0.23, 30
1.00 / 0.58, 100 1.00 / 0.69, 300 0.97 / 0.72, 1 000 0.97 / 0.78. No setting gives a switch
with a holding control, and none recognises the recorded plays clearly better than Adam at
0.05, so the regressor is unchanged; gradient descent at 100's switch is not adopted (its
unperturbed run grasps too, and it recognises lifts less well).

The perturbation, chosen by what play 2's PB explains (session 12, 2026-12-18; the same network
and settings; scripts under ``lead12/h17``). First a finding: the hook of the earlier sessions
(3 cm toward the centre) also *stopped* the ball, since ``displace_ball`` sets the velocity it
is given and zero without one; the paragraph above is of that ``"shift_stop"``. The
candidates, each at every step 40-80, the robot acting on a PB held at ξ1, the window's vision
error evaluated under ξ1 and ξ2 (the regression's own criterion: it can only go to ξ2 if ξ2
explains the window better); share of the 30 steps +10..+39 after the perturbation with ξ2's
error lower: the ball moved 3 cm with its velocity kept (``"shift"``) at most 0.5 (at 55-56 and
76; 0.2-0.43 at 69-75), 0 at 60; moved and stopped (``"shift_stop"``) 0 at 60, 0.93 at 65,
0.5-0.6 at 53-56, 0.6-0.63 at 79-80, 0-0.23 at the other steps; placed on the centre line at
rest (``"centre_rest"``, play 2's start) 1.0 at 40 and at 67 (ξ2 lower from step +8 and +10 on;
mean error over +0..+29 1340e-6 under ξ1 against 607e-6 under ξ2 at 40, 1318 / 763 at 67),
0.6-0.63 at 58 and 79-80, 0.27 at 41, 0.13 at 42, 0-0.03 at 43-56 and 70-78. In no case is ξ2
lower in the first 8 steps after the perturbation: the window still holds the rolls before it;
ξ2 wins 8-34 steps later, and only where the ball comes to lie still where the ξ1 robot does not
reach it again (0-1 crossings in the 40 steps after each with a share of 0.5 or more, 2-3 after
each with none). At step 40 the ball is arriving at the left hand (y = -6.5 cm, 12.9 cm/s).
Adopted by that diagnostic (the largest share, then the larger margin over +0..+29):
``PERTURBATION`` = ``"centre_rest"`` at ``PERTURB_AT`` = 40. It is a knife-edge (0.27 at 41,
0.13 at 42), which says how little of our world play 2's PB explains. (A first pass of this
scan, and the session-11 diagnosis above, evaluated the full window from the context of the
observation one step older than its first, the bug fixed in the regressor; corrected, the
shares moved by up to 0.25 and the choice did not change.) With the regressor as it stands (Adam
at 0.05) the perturbed run does not switch, on two counts: the PB had drifted before the
perturbation (nearer ξ2 in 20 % of steps 0-39, at (0.24, 0.46) at step 39, so already nearer ξ2
at step 40), and though the robot grasps at steps 51 and 88 (crossings at 66 and 89) the PB ends
at (0.0, 0.0), nearer ξ1; the control is the run of before (crossings at 63, 72, 74, ...,
grasps at 72 and 73, the PB ending at (1.0, 0.27)).

``book`` since session 12 (2026-12-18; seed 0; ``"centre_rest"`` at 40; from the command line
``reproduce tani2014_rnnpb --scale book``: 334 CPU s by ``/usr/bin/time``, 18.3 min of wall
time at a load average of about 7): 2 of 6 claims, every metric as in session 11 but the
switching runs': RMSE 0.0064, closed-loop arm RMSE 0.0071 and 0.0081, PB separation 7.99,
recognition 6 of 6, play 1 not regenerated (9 crossings), play 2 regenerated,
``primed_extra_rolls`` [12, 11, 9, 7], ``seen_ball_generation`` rolls [9, 11], grasps [6, 6],
``watched_roll_nearer_1`` 1.00; no switch (above), no control, ``window_sweep`` [None, None,
None].

Why the unperturbed run does not keep rolling (session 12): the robot's closed loop with the
drifting PB, not its rolls. The same Adam-0.05 regressor as an *observer* of the robot playing
on a PB held at ξ1 (it rolls 12 times in 200 steps; the regressor watches and does not act) keeps
the PB nearer ξ1 in 97 % of steps 0-59 and 86 % after, ending at (0.39, 0.32): the regression is
sound on the robot's own rolls, as on the tutor's (``watched_roll_nearer_1`` 1.00). Acting on
it, the same regressor moves the PB from the first step ((0.44, 0.19) -> (0.35, 0.34) by step 5,
the observer's path exactly, since the worlds agree until then): the hands differ from the held
run's by > 1 mm from step 1, the first stroke is weaker (the ball at 3.9 cm at step 30 where the
held run's is at 6.0, short of the catching hand), the ball then lies between the hands
(y -0.8 to 1.7 cm over steps 35-75), which play 2 predicts, and the PB goes to ξ2 (nearer ξ2 in
40 % of steps 0-59) and the robot grasps at 72. The early steps are where Adam hurts: with 1-20
transitions in the window the error is about 1e-5, and its normalised steps move the PB anyway.
Measured, not adopted, with ``"centre_rest"`` at 40 (perturbed / unperturbed run): no regression
before the window is full (30 steps; the passes skipped) with Adam 0.05: no switch (10
crossings, no grasp, the PB ends at (0, 0)) / grasp at 104 (PB again (0, 0)); Adam 0.005: grasp
at 75 but PB nearer ξ1 at the end / grasp at 131; with the 30-step wait: grasp at 197 / grasps
at 135; Adam 0.001: no switch (26 crossings, PB stays near ξ1) / kept rolling (17 crossings);
with the wait: *switch* (grasps at 110, PB (0.23, 0.87)) / grasp at 107; plain gradient descent
ε 1: no switch / kept rolling, with the wait the same; ε 5: *switch* (the PB nearer ξ2 from
step 65, grasps at 161, 191, 194, after 3 more rolls) / *kept rolling* (12 crossings, PB at ξ1);
with the wait: switch / grasps at 128; ε 20: grasps at 109 but the PB nearer ξ1 at the end /
kept rolling, with the wait the same; ε 100: grasps at 101, PB nearer ξ1 / grasps at 142; with
the wait: no grasp / the PB ends nearer ξ2 (0.02, 0.74). One
setting of 14, gradient descent at ε 5, gives both; it is not adopted: it was found by the
switch claim itself, its neighbours (the wait, ε 1 or 20) lose one or the other, the same
perturbation one or two steps earlier or later (38, 39, 41, 42) gives it no switch (at 39 the PB
ends nearer ξ2 but the robot never grasps; at 41 and 42 it grasps with the PB nearer ξ1), and
it does not recognise recorded lifts (the calibration below: rolls 1.00, lifts 0.13, where Adam
at 0.05 has 0.99 / 0.85). The closed loop is that sensitive: the verdicts flip with any small
change of the regressor or of the step.

**Session 13 (2026-12-18): a regressor that does not move on noise, and play 1's tempo.**
(The book network of sessions 11-12, seed 0; scripts and logs under ``lead13/h17``.) The rule,
written down (``lead13/h17/RULE.md``) after a first look at the error and gradient levels and
before any calibration or switching run of the session: (1) the level is measured on
the robot's own unperturbed play (:func:`own_play_errors`: 8 runs on a PB held at ξ1, the ball's
start jittered as the tutor's is, 200 steps; the runs in which it rolls); (2) the candidates are
Adam at 0.05 as it stands, Adam at 0.05 with a dead band (``OnlinePBRegressor(dead_band=...)``: no
update while the window's error is below it) at the 95th and 99th percentile and the maximum of
that error, and Adam at 0.05 with ``eps`` at the 95th percentile and the maximum of |∂L/∂ρ| (steps
proportional to the gradient below it); (3) each must recognise recorded plays no worse than Adam
at 0.05 (the calibration of session 11: the regressor from ξ1 watching ``play_data(3, 10)``, the
share of steps nearer the right PB at least 0.99 on rolls and 0.85 on lifts), and of those the one
that drifts least as an observer of the robot playing on a PB held at ξ1 in the control's world is
chosen; (4) the switch and its control are then run once with it. Measured: the robot rolls in 6
of the 8 runs (11-12 crossings; with the ball 7.6 or 9.9 mm off toward +y it never rolls); over
those 6 the window's vision error under ξ1 has its 95th percentile at 99e-6, its 99th at 298e-6,
its maximum at 313e-6, and |∂L/∂ρ| 1.7e-4 and 4.3e-4. In the control's world it is 7-27e-6 over
the first 40 steps (the gradient 0.2-25e-6) and at most 75e-6 in 200; after ``"centre_rest"`` at 40
it is 179e-6 at once and 0.5-2.5e-3 from step 48. Calibration (rolls / lifts) and drift (mean
distance of the PB from ξ1): Adam 0.05 0.994 / 0.852, 0.141 (nearer ξ1 in 90 % of the steps); dead
band 95th 1.000 / 0.740, 0; 99th 1.000 / 0.635, 0; maximum 1.000 / 0.635, 0; ``eps`` 1.7e-4 0.969 /
0.818, 0.131; 4.3e-4 0.938 / 0.767, 0.120. Only Adam at 0.05 passes, so the regressor is unchanged
and so are the switch and its control (re-run: grasps at 51 and 88 with the PB already nearer ξ2 at
the perturbation; the control grasps at 72). Why the dead bands fail: they recognise a lift later.
Watching the three new lifts the 95th-percentile band first leaves ξ1 at steps 61, 1 and 38, Adam at
0.05 at 1, 1 and 29; but part of Adam's lead is the very drift on noise: on the first lift it is
nearer ξ2 from step 1, where the window's error is 13e-6, and nearer ξ1 again for 54 later steps.
Counted only from the step at which the demonstration's ball first moves (20-23), Adam has 0.993 /
0.895, the band 1.000 / 0.795: still worse on lifts. Measured and not adopted (``dead_band_switch``):
with the 95th-percentile band the control keeps rolling (12 crossings; in the control's world the
error never reaches the band, so the PB stays at ξ1 exactly) and the perturbed run at 40 switches by
the verdict (delay 11, grasps at 88 and 115, the PB ending at (0.0, 0.26): 0.442 from ξ2, 0.446 from
ξ1), but of the same perturbation at 38, 39, 41 and 42 only 38 switches (at the others the robot
grasps at 140, 90, 111 with the PB ending nearer ξ1): a knife-edge, like gradient descent at ε 5;
with the 99th the PB goes nearer ξ2 33 steps after the perturbation and the robot never grasps. A
dead band buys the control by construction, not the switch. (Session 12's calibration of gradient
descent watched the six demonstrations as one batch, whose loss divides each stream's gradient by
6, so its ε were in effect 6 times smaller; Adam's steps are unaffected. This session's candidates
were judged with the ``eps`` divided by 6 accordingly, which is exactly Adam on one stream.)
``book`` since session 13 (seed 0; ``reproduce tani2014_rnnpb --scale book``: 327 CPU s by
``/usr/bin/time``, 14.2 min of wall time at a load average of about 5): 2 of 6 claims, every
metric as in session 12 (RMSE 0.0064, closed-loop arm RMSE 0.0071 and 0.0081, PB separation 7.99,
recognition 6 of 6, play 1 not regenerated (9 crossings), play 2 regenerated, no switch, no
control, ``window_sweep`` [None, None, None]), and ``dead_band_switch`` = level 9.9e-5, switched
(delay 11), kept rolling: the numbers above.
Play 1's tempo, traced in the world (from ξ1, 260 steps, against the seed-0 demonstration; first
nine rolls): the position controller has no lag (the joints sensed at t + 1 equal the predicted
joints of t to 1e-16 in the closed loop too: the network is fed exactly the joints it reached, so
nothing compounds); the wait at the catching hand is *shorter* (the ball rests 0 steps on the rolls
toward -y and 4.8 toward +y; the tutor 5.0 and 6.2); the time goes into rolling: the ball moves
14.8 and 8.8 steps per roll against 6.6 and 6.0, since the strokes are slower (the ball at most
1.96 and 2.16 cm per step against 3.06 and 3.10, the pushing hand 1.74 against 2.78), and on the
rolls toward -y the right hand does not stop the ball: it meets it still rolling 8.2 cm from the
centre (the tutor's stops at 6.6) and strikes it back at once. A period of 14.2 steps against 11.9
is the network's slower closed-loop stroke; the open choices that set the ball's speed (``MU_ROLL``,
``PALM``) stay as the tutor's world fixed them. A longer closed-loop stage, measured and not
adopted (the rule, before the run: adopted if the period comes within a step of the tutor's with
play 2 kept and the closed-loop arm error not higher): the book network continued with the arms
fed back (Adam 1e-4, clipped) for 2 000 to 10 000 epochs, judged in the world every 2 000, rolls
every 13.8, 13.7, 13.6, 13.4 and 13.6 steps (10, 10, 10, 10 and 9 crossings within play 1's 161
steps; closed-loop arm RMSE 0.0057-0.0063 and 0.0071-0.0076, before 0.0071 and 0.0081) while from
ξ2 it grasps 3, 3, 2, 4 and 6 times (6 before): the stroke quickens a little, play 2 pays for it.

**Session 14 (2026-12-18): why the strokes are slow, and remedies that did not keep play 2.**
(The same book network; scripts, logs and the rule under ``lead14/h17``.) *Where the speed is
lost* (:func:`stroke_steps`, the metric ``stroke_peak_ratio``): each of the tutor's flicks moves
the pushing hand 1.0, 2.9 and 1.0 cm in three steps. At the 13 flick peaks of play 1 (the
hands' y by forward kinematics) the network's teacher-forced one-step prediction, from the
tutor's true state, already steps only 0.66 of the tutor's step on average (0.18-0.95; 1.4-2.0
cm on the strokes of one hand, 2.1-2.7 on the other's), while over the five steps around a peak
it moves the hand 0.91 as far: the stroke is learned smeared over its neighbouring steps, late
at its onset (0.4-1.0 cm where the tutor moves 1.0) and long at its end (1.0-1.8 where the tutor
moves 1.0, 0.2-1.1 where it has nearly stopped, 0.1-0.3). This is the one-step predictor's
regression toward its neighbours' steps, not an effect of the closed loop: with the arms fed back (the
demonstration's ball seen) the peaks are 0.61 of the tutor's, about the teacher-forced ones
(1.2-1.5 and 2.1-2.6 cm), and in the world from ξ1 the largest hand step is 2.2 cm (the tutor's
3.3). Of the whole stroke steps (the tutor's hand > 1 cm) the prediction along the true step is
0.91 (median 0.94), and the teacher-forced joint error is 0.0057 there against 0.0040 elsewhere.
*The world*: a contact gives the ball the hand's step speed (an inelastic push,
``HumanoidWorld._ball_contacts``); the tutor's commands played 1, 1.5, 2, 3 and 4 times slower
(:func:`slowed_rolls`) give the ball at most 0.93, 0.94, 0.93, 0.94 and 0.90 times the hand's
fastest speed (0.33, 0.22, 0.17, 0.11, 0.08 m/s) and 11, 11, 11, 11 and 2 crossings: there is a
threshold, but between 3 and 4 times slower (a ball at 0.1 m/s rolls 10 cm on ``MU_ROLL``), far
below the network's strokes (1.2-2.6 cm per step, 0.12-0.26 m/s). So the slower strokes cost
tempo only, never a crossing. *Remedies, by a rule written before their runs*
(``lead14/h17/RULE.md``; each a finishing stage (:func:`finish`) after ``PAPER_SCHEDULE`` with a
fresh Adam, clipped, both plays together, judged once at its end; adopted if play 1 crosses
within one of the tutor's 11 with no grasp, play 2 grasps 6 times and lands at least 5 with no
crossing, and the teacher-forced and each closed-loop arm RMSE are at most 1.2 times the book
network's (0.0064; 0.0071, 0.0081)). Measured (play 1 crossings; play 2 grasps / lands /
crossings; teacher-forced RMSE; closed-loop arm RMSE; roll period over 260 steps, the tutor's
11.9, the book network's 14.2):

* K1, arms fed back, Adam 3e-5, 10 000 epochs: 10; 2 / 2 / 1; 0.0064; 0.0055, 0.0073; 13.4;
* K2, arms fed back, 1e-4, 6 000 epochs, the stroke-weighted loss (:func:`stroke_weights`, the
  arm dims of step t weighted 1 + 4 |Δq_t| / max |Δq|): 10; 5 / 5 / 2; 0.0060; 0.0062, 0.0076;
  13.6;
* K3, the same teacher-forced: 11; 1 / 1 / 1; 0.0025; 0.065, 0.086; 12.6 (the tutor's tempo
  and the lowest teacher-forced error of any network of this chapter, but the closed loop with
  the demonstration's ball diverges and play 2 is lost);
* K4, arms fed back, 1e-4, 6 000 epochs, the arm dims weighted 4: 9; 4 / 4 / 1; 0.0056; 0.0061,
  0.0075; 14.1;
* K5 and K6 (written after K1 and K2), only play 1's PB trained (Adam 1e-3, 3 000 epochs,
  fed back; plain and stroke-weighted): 9; 6 / 5 / 0 (play 2 untouched by construction); 14.2:
  the PB alone does not change the stroke;
* K7, K2 with play 2's sequence weighted 2: 9; 5 / 5 / 1; 0.0059; 0.0063, 0.0075; 13.9;
* K8 and K9 (written after K1-K6): K3 then 4 000 fed-back epochs (1e-4): 9; 3 / 3 / 0; 0.0049;
  0.0107, 0.0091; 14.7; K2 at 3e-5: 9; 5 / 4 / 0; 0.0061; 0.0059, 0.0075; 14.2.

None passes (play 1 regenerated in K1-K3 and lost play 2 each time), so nothing is adopted
(``FINISH`` is empty; the switch and its control were not re-run, as the rule said). The
candidates' ``stroke_peak_ratio`` (teacher forced / fed back; measured after the verdict) backs
the diagnosis: the book network 0.66 / 0.61, K1 0.68 / 0.67, K2 0.69 / 0.64, K4 0.66 / 0.64, K7
0.64 / 0.64, K9 0.68 / 0.66, K5 and K6 as the book network; only K3, trained teacher-forced on
the stroke weights, sharpens the learned stroke (0.87) and only it rolls at the tutor's tempo,
while its fed-back peaks collapse (0.15; K8 0.64 / 0.49). *Why play 2
is lost so easily* (a diagnosis, measured after the rule's verdict, not a new rule): the book
network's plays are themselves marginal in the world. From ξ1 and ξ2 with the ball's start
jittered as the tutor's demonstrations jitter it (:func:`jittered_generation`: s.d. 5 mm, clipped
at 2.5 s.d., ``config.rng(1000)``; 8 starts and the default), the book network crosses 9, 9, 0, 9, 9, 0, 9, 9,
8 times (play 1 matched at no start) and grasps 6, 6, 5, 0, 6, 6, 0, 0, 3 times, with a crossing
at five starts (play 2 matched at 4 of 9, the default start among them). The candidates are
no steadier (play 1 matched at 1-2 of 9, play 2 at none). So "play 2 kept" at the default start
is a knife-edge that any change of the weights may move, and the claim
``generation_reproduces_plays`` (one start, as the issue's protocol) should be read with that.
*One PB per demonstration, three demonstrations per play* (session 14, measured, not adopted; the
question and what would count as "more robust" written before the run in ``lead14/h17b/RULE.md``,
the script ``lead14/h17b/perdemo.py``). The standard RNNPB scheme instead of one demonstration per
play: ``play_data(3, 0)`` (other draws of the tutor than the book's: 11 crossings, or 6 grasps and 6
lands, in each), six PBs (``n_seq`` 6, each sequence its own), trained as :func:`train` over
``PAPER_SCHEDULE`` (seed 0; 437 CPU s, 20.4 min of wall time at a load average of 5-7).
Teacher-forced RMSE 0.0076 (per demonstration 0.0092, 0.0062, 0.0063 in play 1; 0.0085, 0.0088,
0.0060 in play 2), arms fed back 0.0106, 0.0118, 0.0105 and 0.0129, 0.0112, 0.0113 (the book
network: 0.0064; 0.0071 and 0.0081). From each learned PB at the nine starts of
:func:`jittered_generation`: play 2's three PBs match at 9, 9 and 9 of 9 (6 grasps at every start,
5-6 lands, no crossing; the book network 4 of 9), so play 2 becomes robust to the ball start; play
1's match at none (crossings 3, 4, 0, 2, 2, 0, 2, 2, 3 / 2, 2, 0, 3, 2, 0, 2, 2, 3 / 0, 2, 0, 3, 0,
0, 0, 0, 4, no grasp; the book network crosses 8-9 times at 7 of the 9), and from the ball starts of
its own three demonstrations 0-2 times: play 1 is lost, not made robust. The PBs: play 1's lie close
together ((0.26, 0.06), (0.31, 0.01), (0.18, 0.14), 0.08-0.19 apart), play 2's spread wide ((0.66,
0.49), (0.31, 0.84), (0.81, 0.29), 0.25-0.74 apart), 0.58-0.84 from play 1's; so the plays do not
cluster apart by the rule's test (the largest distance within a play, 0.74, is above the smallest
between plays, 0.58), though each PB's nearest other PB is one of its own play's. Read so (not
measured further): the extra demonstrations steady the grasp, which tolerates the PBs' spread,
and cost the roll, whose fed-back arm error rose by about half. With *two* demonstrations per
play (written into the rule after the three were seen; ``play_data(2, 0)``, four PBs, 356 CPU s,
11.4 min of wall time) both plays gain, by the rule's "more robust" (the mean over a play's PBs at
least the book network's count + 2) but not outright (every PB at 8 of 9 or more): play 1's two PBs
match at 3 and 3 of 9 (crossings 10, 0, 0, 3, 10, 10, 3, 1, 3 / 10, 0, 10, 0, 10, 1, 1, 0, 0; one
grasp once), play 2's at 8 and 7 (both fail at the same start, 2 and 0 grasps there); teacher-forced
RMSE 0.0083, arms fed back 0.0058, 0.0057 and 0.0073, 0.0057, below the book network's; the PBs
cluster apart ((0.01, 0.28), (0.30, 0.02) and (0.83, 0.63), (0.71, 0.85): 0.39 and 0.24 within a
play, 0.81-0.93 between). Play 1 thus rolls all-or-nothing (10 crossings or 0-3) by the start, as
the book network does (9 or 0), at fewer starts than it (3 against 7). One seed and one training
each: the difference between two and three demonstrations is not explained. The default stays one
demonstration per play.
``book`` since session 14 (seed 0; ``reproduce tani2014_rnnpb --scale book``: 368 CPU s by
``/usr/bin/time``, 19.2 min of wall time at a load average of about 6): 2 of 6 claims, every
metric as in session 13 (the same network: RMSE 0.0064, closed-loop arm RMSE 0.0071 and 0.0081,
PB separation 7.99, recognition 6 of 6, play 1 not regenerated (9 crossings), play 2
regenerated, no switch, no control, ``window_sweep`` [None, None, None], ``dead_band_switch``
switched with delay 11 and kept rolling), and ``stroke_peak_ratio`` 0.66 (teacher forced) and
0.61 (arms fed back).

The measurements below this paragraph, down to the ``paper`` run, were made on the default
table (friction 0.03), where a stroke 1.25-1.5 times slower than the tutor's already fails.

Why play 1 is not regenerated (measured; :func:`primed_rolls`). The tutor plays play 1 for the
first 0, 40, 60 or 100 steps (0, 1, 3 or 6 of its rolls), then the network, which has been
reading the world all along from play 1's PB, takes over; the control hands over to a robot
that only holds the tutor's last command. The network's runs cross the centre line exactly as
often as the holding robot's (``primed_extra_rolls`` = 0 at every hand-over): it never rolls the
ball itself, not even the stroke right after the tutor's last roll, with the ball resting
against the pushing hand as in the demonstration. Its strokes are too slow, not missing or
late: the demonstration's stroke moves the hand 5 cm in two to three steps and sends the ball
rolling to the other hand; the network's moves it as far over about ten steps, and the ball,
pushed at the hand's low speed, stops (rolling friction) about 2 cm short of the centre line.
The earlier 20 000-epoch network, given the demonstration's ball instead of the world's, stroked
just as slowly, so it is not a sensing problem but the closed-loop accuracy of the arms: with
the arms fed back the error is larger than the teacher-forced one and sits at the strokes (in
the earlier networks up to 0.1 in a scaled joint at the first stroke). Teacher forcing hands
the network every step of a stroke; in closed loop it must make them, and a smoothed stroke
does not roll the ball.

Measured (seed 0, ``book``; 5.1 and 5.7 min of CPU in two runs, 14.5 and 15.3 min of wall
time, on a 2-core machine shared at a load average of 4-5; earlier 7.9 min of CPU at a load of
7-10, the same numbers): teacher-forced RMSE 0.0048 (paper < 0.0003), closed-loop arm RMSE 0.0085
(play 1) and 0.0061 (play 2), PB separation 5.0, recognition 6/6 from vision, play 2
regenerated in the world (6 grasps, 5 lands), play 1 not (no crossing; ``primed_extra_rolls`` =
[0, 0, 0, 0]: after 0, 1, 3 or 6 of the tutor's rolls the network adds none, its stroke covering
5 cm in about ten steps and leaving the ball about 2 cm short of the centre line; seeing
the demonstration's ball instead of the world's, :func:`seen_ball_generation`, it still
crosses 0 times, and it grasps 6 times in both runs of play 2), and so neither the switch
out of rolling nor the rolling control holds: fed the errors of a robot that does not roll,
the online regression moves the PB nearer play 2's by step 40 without any nudge (it
saturates at (1, 1)), and the robot grasps at step 42, before the nudge at 60;
``window_sweep`` = [None, None, None]. Before the closed-loop stage (20 000 epochs, 5.8 min of
CPU) the numbers were RMSE 0.0045, closed-loop arm RMSE 0.021 on play 1, separation 4.5, the
same verdicts, and ``window_sweep`` = [None, None, 9].

Why the unperturbed run leaves play 1 (measured; :func:`watched_regression`, re-measured
2026-12-18 at ``book``, seed 0, 282 s of CPU and 8.4 min of wall time at a load average of
about 4, every number above unchanged: 2 of 6 claims). The same online regression, from ξ1
with the same window and passes, watching a new demonstration of play 1 (the tutor rolling)
keeps the PB nearer ξ1 in 88 % of the steps (``watched_roll_nearer_1``), leaning toward ξ2 for
at most 9 steps around some strokes, and ends at ξ1 ((0.38, 0.42); learned (0.34, 0.38)). In
the robot's own unperturbed run the PB leaves ξ1 for good at step 40 and the robot grasps at
step 42 (and 64, 85, 105): its first stroke moved the ball 7 mm, and from step 20 on the ball
lies still at y = 7 mm, which play 2 predicts and play 1 does not. The regression is sound;
the spontaneous switch is the failure to roll seen from the PB.

Measured before the closed-loop stage was added (seed 0, ``paper``, then 50 000 epochs with
the arms at most half fed back: ``python -m seqbook reproduce tani2014_rnnpb --scale paper``;
10.9 min of CPU, 70 min of wall time at a load average of 8-25): RMSE 0.0025, PB separation
1.5, recognition 5/10, neither play regenerated in the world, no switch (the PB was already
nearer play 2's at the nudge), no rolling control; ``window_sweep`` = [None, None, 18]. More
epochs lowered the teacher-forced error but did not give a network that rolls the ball in
closed loop. Re-run with the closed-loop stage (2026-12-18, seed 0, the same command; 641 s
of CPU, 17.5 min of wall time at a load average of about 3): RMSE 0.0033, PB separation 2.04,
recognition 6/6, play 2 regenerated and play 1 not, no switch, and the unperturbed run leaves
play 1 too: 2 of 6 claims, as at ``book``. ``seen_ball_generation`` gives rolls [0, 11] and
grasps [6, 6] there: at this budget the flick's network also rolls only when it sees the
demonstration's ball.

``quick`` since session 12 (issue #17; seed 0): ``QUICK_SCHEDULE``, 6 000 epochs of the book
schedule's stages cut short (2 000 at 0.01, 2 000 at 0.003, 1 000 with the arms half fed back,
1 000 wholly fed back, clipped), recognition of one new demonstration per play with 60 search
steps, switching runs of 120 steps with 10 passes (window 30; sweep 10, 30, 60). The whole
chapter at ``quick`` then takes 65 CPU s (``/usr/bin/time`` of ``jupyter nbconvert --execute``,
user + system; 94 s with 20 passes and the unbatched :func:`slowed_rolls`, now one batched
world: the same counts in 3.9 s instead of 10.8). What it shows (not the book's numbers): RMSE
0.0082, closed-loop arm RMSE 0.013 / 0.011, PB separation 5.3, recognition 2 of 2, play 2
regenerated in the world (6 grasps, 5 lands), play 1 not: from ξ1 the hands move for about 20
steps and come to rest without touching the ball (0 crossings; ``primed_extra_rolls`` [0, 0, 0,
0], though once handed over the network pushes the ball a few cm); the switching runs stall the
same way (the ball never moves, no grasp, the PB drifts to about (0.44, 0.44), nearer ξ2 from
step 11), so no switch and no rolling control; ``window_sweep`` [None, None, None];
``watched_roll_nearer_1`` 0.975. The 70 epochs of before learned nothing (RMSE 0.066, both PBs
near (0.45, 0.5), separation 0.18, no event in the world, every figure flat). Also measured, not
adopted: 1 500 epochs in each of four stages, the last at 3e-4 (RMSE 0.0094, play 2 with 5
grasps and a crossing from ξ2, play 1 hands at rest after step 60 as before); 2 000 / 2 000 and
2 000 wholly fed back at 1e-3 (no half stage; 50 CPU s of training: RMSE 0.0089, 5 grasps from
ξ2, play 1 at rest); 3 000 / 2 000 and 1 000 fed back at 1e-4 (RMSE 0.0073, 2 grasps, play 1 at
rest). None rolls, and the adopted one keeps play 2 best. No quick budget
rolls the ball from ξ1: ``book``'s 26 000 epochs did not either (0 crossings, above).

Seeds: the demonstrations of play ``k`` use ``seed + k``, the new demonstrations for recognition
``seed + 10 + k``, the weights ``seed``. Departures from the paper: Adam instead of the paper's
gradient descent; the world, the hands and the tutor are simulated.
"""

from __future__ import annotations

import numpy as np

from seqbook import config, nn
from seqbook import loop as L
from seqbook.experiments import OURS, Result
from seqbook.robots import humanoid as hum
from seqbook.tasks import tutor

DESCRIPTION = (
    "Chapter 08: RNNPB ball play — two plays in one network with PB, generated in the world, "
    "recognised from vision, switched by online PB regression (Tani 2014, §III-A)"
)
METRICS = (
    "train_rmse",
    "pb_separation",
    "generation_play_match",
    "recognition_accuracy",
    "switch_happened",
    "switch_delay_steps",
    "no_switch_without_perturbation",
    "window_sweep",
    "closed_loop_arm_rmse",
    "primed_extra_rolls",
    "seen_ball_generation",
    "watched_roll_nearer_1",
    "dead_band_switch",
    "stroke_peak_ratio",
)
CLAIMS = (
    "train_rmse_small",
    "pb_separated",
    "generation_reproduces_plays",
    "recognition_from_vision",
    "perturbation_switches",
    "no_switch_unperturbed",
)

N_X, N_HIDDEN, N_CONTEXT, N_PB = 11, 50, 70, 2
#: play 1: roll the ball left <-> right, six cycles (the primitives' default stroke, a flick)
ROLL = ["ball_ready"] + ["roll_left", "roll_right"] * 6
#: the measured alternative stroke of the module docstring: the pushing hand carries the ball
#: up to 12 cm in 1 s, stopping 1.5 cm before the catching hand (not the default; see there)
CARRY_STROKE = {"depth": 0.12, "push": 1.0, "gap": 0.015}
#: play 1 with the carrying stroke
ROLL_CARRY = ["ball_ready"] + [("roll_left", CARRY_STROKE), ("roll_right", CARRY_STROKE)] * 6
#: play 2: grasp the ball at the centre, lift it, drop it, six cycles
LIFT = ["approach", "grasp", "lift", "drop_ball"] * 6
PLAYS = {"roll": ROLL, "lift": LIFT}
VISION = np.r_[np.ones(3), np.zeros(8)]  # the ball dims of the 11-D perception
#: half-width [m] of the hands' palms in the ball world (our choice; see the module docstring)
PALM = 0.02
#: rolling friction of the ball on the table (deceleration ``MU_ROLL * g``; our choice, see the
#: module docstring: the default 0.03 stops a ball pushed by a stroke 1.5 times slower than the
#: tutor's flick; 0.005, a hard ball on a hard table, lets one 3 times slower still roll)
MU_ROLL = 0.005
#: the world of every ball play here: the table world with palms on the hands and ``MU_ROLL``
WORLD = hum.WorldParams(palm=PALM, mu_roll=MU_ROLL)
#: share of the own prediction in the arm inputs in the second half of training (our choice)
ARM_BETA = 0.5
#: bound on the gradient norm in the last, closed-loop stage (arms fed back fully; our choice)
CLIP = 1.0
#: hand-over steps of the diagnosis :func:`primed_rolls` (after 0, 1, 3 and 6 of the tutor's rolls)
PRIMED = (0, 40, 60, 100)
#: hand-over steps of the on-robot corrections (:func:`corrections`; our choice)
HANDOVERS = (15, 40, 70, 100, 130, 160)
#: the on-robot corrections as measured at ``book`` (module docstring: up to 3 rounds of 2 000
#: epochs, the arms fed back (``beta`` 1), clipped; variants there); not adopted
DAGGER_MEASURED = dict(rounds=3, epochs=2000, lr=1e-4, beta=1.0, handovers=HANDOVERS)
#: the default of every scale: no on-robot rounds (they did not improve the claims)
NO_DAGGER = dict(rounds=0, epochs=0, lr=1e-4, beta=1.0, handovers=HANDOVERS)
#: the start PBs of recognition (our choice; the paper gives no start): the neutral PB 0.5 and
#: every learned PB. Each new demonstration is searched from each (``rec_iter`` Adam steps) and
#: keeps the PB of the lowest vision-only prediction error, the very loss the search descends, so
#: no criterion of the claim enters the choice. Why: error regression is a local descent, and
#: from a single start on a flat stretch of the error it stalls (measured on the 50 000-epoch
#: network: one new lift's search from 0.5 stays at (0.485, 0.457), error 0.000521 -> 0.000513,
#: after 150, 500 or 1 000 steps alike; from ξ2 it reaches (0.291, 0.493), error 0.000235).
#: ``("neutral",)`` is the single neutral start of before. The online switching regressor is
#: another thing: it starts at play 1's learned PB, where the robot is (Tani 2014, Fig. 4).
REC_STARTS = ("neutral", "learned")
#: the perturbation of the switching run, "toward the centre" (our choice, session 12; the paper
#: says only "a small unexpected shift of the ball toward the centre"): ``"centre_rest"`` places
#: the ball on the centre line (y = 0, x kept) at rest, play 2's start. Chosen, with ``PERTURB_AT``,
#: by what the regression descends, not by the switch: on the book network, the robot acting on
#: a PB held at ξ1, the window's vision error under ξ2 must fall below that under ξ1 after the
#: perturbation. Share of steps +10..+39 after it with ξ2 lower (perturbations at steps 40-80):
#: ``"centre_rest"`` at 40 and at 67: 1.0 (first lower at +8 and +10; mean error over +0..+29
#: 1340 vs 607e-6 and 1318 vs 763e-6, so 40), at 79-80: 0.6-0.63, at 58: 0.6, at 41: 0.27, at
#: 42: 0.13, at 43-56 and 70-78: 0-0.03; ``"shift_stop"`` (3 cm and the ball stopped, what the
#: hook did until session 12 without saying so: ``displace_ball`` zeroes the velocity) at 60: 0
#: (the old setting), at 65: 0.93, at 53-56: 0.5-0.6, at 79-80: 0.6-0.63, at most other steps
#: 0-0.23; ``"shift"`` (3 cm, velocity kept) at most 0.5 (55-56, 76), at 60: 0. ξ2 wins only
#: 8-34 steps after a perturbation, once the ball lies still where the ξ1 robot does not reach
#: it again (0-1 crossings in the 40 steps after each with a share of 0.5 or more, 2-3 after
#: each with none); the module docstring has the rest.
PERTURBATION = "centre_rest"
PERTURBATIONS = ("centre_rest", "shift_stop", "shift")
PERTURB_AT = 40  # step of the perturbation in the switching run (session 11 and before: 60)
NUDGE = 0.03  # m toward the centre line (never past it) of the "shift" perturbations
#: the dead band of the online regressor, measured and not adopted (session 13; module docstring,
#: "Session 13"): the level is this percentile of the window's vision error under ξ1 over the
#: robot's own unperturbed play (:func:`own_play_errors`, the runs in which it rolls). Chosen
#: against, by a rule written before any switching run: it recognises recorded lifts worse
#: (0.74 of the steps nearer ξ2 where Adam at 0.05 has 0.85). The default regressor has none.
DEAD_BAND_PERCENTILE = 95
#: the robot's own unperturbed plays of the dead band's level: the ball's start jittered as the
#: tutor's demonstrations jitter it (s.d. 5 mm, clipped at 2.5 s.d.; ``config.rng(seed + 1000)``)
N_OWN_PLAY = 8
#: the keys of a finishing stage (:func:`finish`) and their defaults
FINISH_DEFAULTS = dict(
    epochs=0, lr=1e-4, beta=1.0, clip=CLIP, weights=None, gain=0.0, pb_rows=None, play_weight=None
)
#: the smallest step [m] of the tutor's pushing hand that :func:`stroke_steps` counts as a flick's
#: peak (the flick's middle step is 2.9-3.3 cm; its neighbours about 1 cm)
STROKE_PEAK = 0.025
RMSE_PAPER = 0.0003
SEPARATION_MIN = 2.0
RECOGNITION_MIN = 0.9


# ---------------------------------------------------------------------------------------------
# data
# ---------------------------------------------------------------------------------------------
def perception(demos) -> np.ndarray:
    """The 11-D perception of a ball demonstration: scaled ball position and 8 arm joints."""
    return np.concatenate([demos.ball, demos.sense[..., 2:]], axis=-1)


def play_data(n_per_play: int, seed: int, world: hum.WorldParams = WORLD, plays=None) -> dict:
    """``n_per_play`` tutor demonstrations of each play in ``world``, padded to one length.

    ``plays`` (default ``PLAYS``): the two plays' primitive chains, play 1 first (e.g.
    ``{"roll": ROLL_CARRY, "lift": LIFT}`` for the carrying stroke of the module docstring).

    Returns a dict with ``x`` (B, T, 11), ``mask`` (B, T), ``play`` (B,) (0 roll, 1 lift),
    ``lengths`` (B,) and ``events`` (name -> (B,) counts of ``cross``, ``grasp``, ``land``).
    """
    if not isinstance(world, hum.WorldParams):
        raise TypeError(f"world must be a WorldParams, got {type(world).__name__}")
    chains = PLAYS if plays is None else dict(plays)
    if len(chains) != len(PLAYS):
        raise ValueError(f"plays must name {len(PLAYS)} plays (roll, lift), got {list(chains)}")
    xs, ms, plays, ev = [], [], [], {e: [] for e in ("cross", "grasp", "land")}
    for k, task in enumerate(chains.values()):
        d = tutor.demonstrations(
            task, n_per_play, config.rng(seed + k), obj="ball", world_params=world
        )
        xs.append(perception(d))
        ms.append(d.mask)
        plays += [k] * n_per_play
        for e in ev:
            ev[e].append(d.events[e].sum(axis=1))
    T = max(x.shape[1] for x in xs)
    x = np.concatenate([np.pad(x, ((0, 0), (0, T - x.shape[1]), (0, 0)), mode="edge") for x in xs])
    mask = np.concatenate([np.pad(m, ((0, 0), (0, T - m.shape[1]))) for m in ms]).astype(float)
    return {
        "x": x,
        "mask": mask,
        "play": np.array(plays),
        "lengths": mask.sum(axis=1).astype(int),
        "events": {e: np.concatenate(v) for e, v in ev.items()},
    }


def _tutor_rolls_once(palm: float, mu_roll: float, seed: int):
    """The tutor's play 1, once, in the ball world with palm half-width ``palm`` and rolling
    friction ``mu_roll``: ``(world, plan, demonstration)``."""
    world = hum.WorldParams(palm=palm, mu_roll=float(mu_roll))
    plan = tutor.plan_demonstrations(ROLL, 1, config.rng(seed), obj="ball", world_params=world)
    return world, plan, tutor.run_tutor(plan)


def replay_rolls(shifts, *, palm: float, seed: int = 0,
                 mu_roll: float = MU_ROLL) -> tuple[np.ndarray, int]:  # fmt: skip
    """The diagnosis of the world: play 1's tutor commands replayed with the ball moved.

    The tutor plays play 1 once (in a world with hands of palm half-width ``palm`` and rolling
    friction ``mu_roll``, default ``MU_ROLL``); its own
    joint-target stream is then replayed, unchanged, in worlds whose ball starts shifted by
    each ``(dx, dy)`` of ``shifts`` [m] from where the tutor had it. Returns ``(crossings
    (S,), the tutor's crossings)``: how many rolls the same commands still make. A robot
    that reproduces a play from its joints alone (a network's closed loop) meets exactly this.
    """
    shifts = np.atleast_2d(np.asarray(shifts, dtype=float))
    if shifts.ndim != 2 or shifts.shape[1] != 2 or not np.isfinite(shifts).all():
        raise ValueError(
            f"shifts must be finite (dx, dy) pairs of shape (S, 2), got {shifts.shape}"
        )
    world, plan, d = _tutor_rolls_once(palm, mu_roll, seed)
    S = shifts.shape[0]
    r = tutor.run_joint_targets(np.repeat(d.targets, S, axis=0), obj="ball",
                                object_xy=plan.object_xy + shifts, world_params=world)  # fmt: skip
    return r["events"]["cross"].sum(axis=1), int(d.events["cross"].sum())


def stretch(targets: np.ndarray, factor: float) -> np.ndarray:
    """A joint-target stream (T, 8) played ``factor`` times slower: ``round(T * factor)``
    steps, linearly interpolated between the original steps (the same path, a slower hand)."""
    targets = np.asarray(targets, dtype=float)
    if targets.ndim != 2 or targets.shape[0] < 2:
        raise ValueError(f"targets must have shape (T >= 2, n), got {targets.shape}")
    if not (np.isfinite(factor) and factor >= 1.0):
        raise ValueError(f"factor must be >= 1 (slower, not faster), got {factor!r}")
    T = targets.shape[0]
    s = np.linspace(0.0, T - 1, int(round(T * factor)))
    i0 = np.floor(s).astype(int)
    i1 = np.minimum(i0 + 1, T - 1)
    f = (s - i0)[:, None]
    return (1.0 - f) * targets[i0] + f * targets[i1]


def slowed_rolls(factors, *, mu_roll: float = MU_ROLL, seed: int = 0) -> tuple[np.ndarray, int]:
    """The diagnosis of the stroke's speed: play 1's tutor commands, played slower.

    The tutor plays play 1 once (seed ``seed``) in ``WORLD`` with rolling friction
    ``mu_roll``; its joint-target stream is replayed ``factor`` times slower for each of
    ``factors`` (:func:`stretch`: the same hand path, the hand ``factor`` times slower), with
    the ball where the tutor had it. Returns ``(crossings (F,), the tutor's crossings)``: the
    crossings of the centre line made by each slowed replay. If they fall with the factor, a
    slower stroke does not roll the ball in that world, whatever moves the hand.
    """
    factors = np.atleast_1d(np.asarray(factors, dtype=float))
    world, plan, d = _tutor_rolls_once(PALM, mu_roll, seed)
    T = int(d.mask[0].sum())
    # one batched world: each stream padded by holding its last target, its crossings counted
    # over its own length only (the worlds of a batch do not interact; the same counts as one
    # replay per factor, in about a third of the time)
    streams = [stretch(d.targets[0, :T], float(k)) for k in factors]
    n = np.array([len(x) for x in streams])
    padded = np.stack([np.pad(x, ((0, n.max() - len(x)), (0, 0)), mode="edge") for x in streams])
    r = tutor.run_joint_targets(padded, obj="ball", world_params=world,
                                object_xy=np.repeat(plan.object_xy, len(streams), axis=0))  # fmt: skip
    cross = np.asarray(r["events"]["cross"], dtype=int)
    out = [int(cross[i, : n[i]].sum()) for i in range(len(streams))]
    return np.array(out), int(d.events["cross"].sum())


def batch_of(data: dict) -> nn.Batch:
    """Next-step batch; the demonstrations of one play share its PB (``index`` = play)."""
    x, m = data["x"], data["mask"]
    return nn.Batch(x[:, :-1], x[:, 1:], m[:, 1:], index=data["play"])


# ---------------------------------------------------------------------------------------------
# learning
# ---------------------------------------------------------------------------------------------
def arm_mix(beta: float) -> np.ndarray:
    """The input mix of training: a share ``beta`` of the own prediction in the 8 arm inputs,
    none in the 3 ball inputs, shape (11,)."""
    if not (np.isfinite(beta) and 0.0 <= beta <= 1.0):
        raise ValueError(f"the arm's share of the own prediction must lie in [0, 1], got {beta!r}")
    return np.r_[np.zeros(3), np.full(8, float(beta))]


def train(data: dict, schedule, seed: int = 0, progress=False):
    """Train ``RNNPB(11, 50, 70, 2)`` with one PB per play; Adam over ``schedule``.

    ``schedule`` is a list of ``(epochs, lr)``, ``(epochs, lr, beta)`` or ``(epochs, lr, beta,
    clip)``: ``beta`` (default 0) is the share of the network's own prediction in its 8 arm
    inputs in that stage (:func:`arm_mix`; the ball inputs are always the demonstration's),
    ``clip`` (default none) a bound on the gradient's norm in that stage (``Adam(clip=)``).
    ``progress`` a bool or a tqdm bar advanced by the epochs. Returns ``(net, history)`` with
    the training loss (MSE) per epoch.
    """
    stages = []
    for st in schedule:
        if len(st) not in (2, 3, 4):
            raise ValueError(
                f"a stage of the schedule is (epochs, lr), (epochs, lr, beta) or (epochs, lr, "
                f"beta, clip), got {st!r}"
            )
        beta = float(st[2]) if len(st) >= 3 else 0.0
        clip = float(st[3]) if len(st) == 4 else None
        stages.append((int(st[0]), float(st[1]), beta, clip))
    net = nn.RNNPB(N_X, N_HIDDEN, N_CONTEXT, N_PB, n_seq=len(PLAYS), rng=config.rng(seed))
    batch = batch_of(data)
    bar = progress if hasattr(progress, "update") else None
    opt = nn.Adam(stages[0][1])
    hist = []
    for epochs, lr, beta, clip in stages:
        opt.lr = lr
        opt.clip = clip
        cb = None
        if bar is not None:

            def cb(epoch, loss, bar=bar):
                bar.update(1)

        kw = {"mix": arm_mix(beta)} if beta > 0 else None
        hist.append(nn.fit(net, batch, opt, epochs, loss_kwargs=kw, callback=cb,
                           progress=progress is True))  # fmt: skip
    return net, np.concatenate(hist)


def stroke_weights(data: dict, gain: float) -> np.ndarray:
    """Loss weights of the next-step batch that favour the strokes, shape (B, T - 1, 11).

    The 8 arm dims of target step t count ``1 + gain * |dq_t| / max |dq|``, with ``dq_t`` the
    demonstration's scaled joint change from t to t + 1 (its norm over the 8 joints; the max over
    all steps of all demonstrations); the 3 ball dims count 1. With ``gain`` 0 every entry is 1.
    (Our choice; see the module docstring, "Session 14".)"""
    if not (np.isfinite(gain) and gain >= 0.0):
        raise ValueError(f"gain must be a finite number >= 0, got {gain!r}")
    x, m = data["x"], data["mask"]
    dq = np.linalg.norm(np.diff(x[..., 3:], axis=1), axis=-1) * m[:, 1:]  # (B, T - 1)
    top = dq.max()
    rel = dq / top if top > 0 else dq
    w = np.ones(x[:, 1:].shape)
    w[..., 3:] += gain * rel[..., None]
    return w


def finish(net, data: dict, stage: dict | None, progress=False) -> np.ndarray:
    """A finishing stage after the training schedule: ``stage["epochs"]`` epochs of a fresh Adam
    (``lr``, gradient clip ``clip``) over both plays, the arms a share ``beta`` fed back
    (:func:`arm_mix`), with loss weights ``weights``: ``None`` (the plain MSE), ``"stroke"``
    (:func:`stroke_weights` with ``gain``) or ``"arms"`` (the arm dims ``gain``, the ball dims 1),
    each play's sequences further weighted by ``play_weight`` (one number per play; default 1);
    ``pb_rows`` (default ``None``, everything trained): train only the PB ``ρ`` of these rows,
    the weights and the other PBs frozen. ``None`` or 0 epochs: nothing (an empty history). Trains ``net`` in place; returns the loss
    per epoch. (Our choice; see the module docstring, "Session 14".)"""
    if stage is None or int(stage["epochs"]) == 0:
        return np.zeros(0)
    st = dict(FINISH_DEFAULTS, **stage)
    unknown = set(st) - set(FINISH_DEFAULTS)
    if unknown:
        raise ValueError(f"unknown keys of the finishing stage: {sorted(unknown)}")
    b = batch_of(data)
    if st["weights"] == "stroke":
        b = nn.Batch(b.inputs, b.targets, b.mask, index=b.index,
                     weights=stroke_weights(data, st["gain"]))  # fmt: skip
    elif st["weights"] == "arms":
        w = np.r_[np.ones(3), np.full(8, float(st["gain"]))] * np.ones(b.targets.shape)
        b = nn.Batch(b.inputs, b.targets, b.mask, index=b.index, weights=w)
    elif st["weights"] is not None:
        raise ValueError(f"weights must be None, 'stroke' or 'arms', got {st['weights']!r}")
    if st["play_weight"] is not None:
        pw = np.asarray(st["play_weight"], dtype=float)
        if pw.shape != (len(PLAYS),) or not np.all(np.isfinite(pw) & (pw >= 0)):
            raise ValueError(
                f"play_weight must be {len(PLAYS)} numbers >= 0, got {st['play_weight']!r}"
            )
        w = np.ones(b.targets.shape) if b.weights is None else np.asarray(b.weights, dtype=float)
        w = w * pw[data["play"]][:, None, None]
        b = nn.Batch(b.inputs, b.targets, b.mask, index=b.index, weights=w)
    trainable = None
    if st["pb_rows"] is not None:
        rows = np.zeros(net.params["rho"].shape, dtype=bool)
        rows[list(st["pb_rows"])] = True
        trainable = {"rho": rows}
    opt = nn.Adam(float(st["lr"]), clip=st["clip"])
    kw = {"mix": arm_mix(st["beta"])} if st["beta"] > 0 else None
    bar = progress if hasattr(progress, "update") else None
    cb = None
    if bar is not None:

        def cb(epoch, loss, bar=bar):
            bar.update(1)

    return nn.fit(net, b, opt, int(st["epochs"]), loss_kwargs=kw, callback=cb,
                  progress=progress is True, trainable=trainable)  # fmt: skip


def open_loop_rmse(net, data: dict) -> float:
    """RMSE of the next-step prediction over the 11 outputs with the demonstrations as input
    (the training error the paper reports)."""
    loss, _ = net.loss_and_grad(batch_of(data))
    return float(np.sqrt(loss))


def closed_loop_arm_rmse(net, data: dict) -> list:
    """RMSE per play of the next-step prediction with the 8 arm inputs the network's own
    prediction and the ball from the demonstration (``mix = arm_mix(1)``).

    In the world the sensed joints *are* the targets predicted one step earlier (the position
    controller follows them with gain 1), so this is the error of the arms in closed loop
    while the ball moves as demonstrated. One float per play."""
    out = []
    for k in range(len(PLAYS)):
        rows = np.flatnonzero(data["play"] == k)
        sub = {"x": data["x"][rows], "mask": data["mask"][rows], "play": data["play"][rows]}
        loss, _ = net.loss_and_grad(batch_of(sub), mix=arm_mix(1.0))
        out.append(float(np.sqrt(loss)))
    return out


def primed_rolls(net, n_primed, n_steps: int, *, seed: int = 0, world: hum.WorldParams = WORLD,
                 roll=ROLL):  # fmt: skip
    """The diagnosis of generation: the tutor plays play 1 for the first ``n_primed[i]`` steps,
    then the network takes over (closed loop from play 1's learned PB, which has been reading
    the world all along).

    Its control: the same hand-over to a robot that only holds the tutor's last command. Both
    run in the world of play 1's demonstration (seed ``seed``, the ball where the tutor had
    it). Returns a dict with ``net`` and ``hold`` (crossings of the centre line over
    ``n_steps``, one per hand-over), ``tutor`` (the tutor's own crossings over the whole
    demonstration), ``hands`` / ``ball`` (the network's runs: hand and ball ``y`` [m], shape
    (S, n_steps, 2) and (S, n_steps)) and ``tutor_hands`` / ``tutor_ball`` (the same of the
    demonstration, (T, 2) and (T,)). If the network rolls the ball itself, ``net`` exceeds
    ``hold``. ``roll``: play 1's primitive chain (default ``ROLL``; ``ROLL_CARRY`` for a
    network trained on the carrying stroke).
    """
    n_primed = np.atleast_1d(np.asarray(n_primed))
    if n_primed.ndim != 1 or n_primed.dtype.kind not in "iu" or (n_primed < 0).any():
        raise ValueError(f"n_primed must be step counts >= 0, got {n_primed!r}")
    n_steps = int(n_steps)
    d = tutor.demonstrations(roll, 1, config.rng(seed), obj="ball", world_params=world)
    S = n_primed.size
    B = 2 * S  # the network's runs, then the holding control's
    w = hum.HumanoidWorld(B, obj="ball", object_xy=d.object_xy, params=world)
    env = L.HumanoidEnv(w, sense="ball")
    st = net.initial_state(0, B, pb=np.repeat(net.pb[:1], B, axis=0))
    N = np.r_[n_primed, n_primed]
    is_net = np.arange(B) < S
    T_demo = d.targets.shape[1]
    cross = np.zeros((B, n_steps), bool)
    hands, ball = np.zeros((S, n_steps, 2)), np.zeros((S, n_steps))
    last = np.broadcast_to(d.targets[0, 0], (B, 8)).copy()
    for t in range(n_steps):
        y, st = net.step(env.sense(), st)
        cmd = np.where(is_net[:, None], L.arm_targets(y[:, 3:]), last)
        if t < T_demo:
            cmd = np.where((t < N)[:, None], d.targets[0, t][None], cmd)
        last = cmd
        ev = env.step(cmd)
        cross[:, t] = ev["cross"]
        hands[:, t] = w.hands[:S, :, 1]
        ball[:, t] = w.obj_pos[:S, 1]
    total = cross.sum(axis=1)
    return {"net": total[:S], "hold": total[S:], "tutor": int(d.events["cross"].sum()),
            "hands": hands, "ball": ball, "n_primed": n_primed,
            "tutor_hands": d.hands[0, :, :, 1], "tutor_ball": d.obj_pos[0, :, 1]}  # fmt: skip


def hands_of(s_arm) -> np.ndarray:
    """The hands' centres [m], shape (..., 2, 3), of scaled arm joints (..., 8) (the perception's
    dims 3-10; forward kinematics, the head plays no part)."""
    s_arm = np.asarray(s_arm, dtype=float)
    full = np.concatenate([np.zeros(s_arm.shape[:-1] + (2,)), s_arm], axis=-1)
    return hum.fk_hands(hum.unscale_joints(full)[..., 2:])


def stroke_steps(net, data: dict, min_step: float = STROKE_PEAK) -> dict:
    """The diagnosis of the slow strokes (session 14): the pushing hand's step at the peaks of
    the tutor's flicks in play 1's first demonstration, as the tutor made it, as the network
    predicts it one step ahead (teacher forced: ``fk(y_t) - fk(x_t)``, projected on the tutor's
    direction) and as the network makes it with its arms fed back (the demonstration's ball
    seen; its own step from its previous output). The pushing hand of step t is the hand whose y
    moves most in the tutor's step t -> t + 1; a peak is a step of at least ``min_step`` [m] not
    smaller than its neighbours. Returns ``t`` (the peaks' steps) and ``tutor``,
    ``teacher_forced``, ``closed_loop`` (the hand's y step there [m], each (n_peaks,))."""
    b = int(np.flatnonzero(data["play"] == 0)[0])
    n = int(data["lengths"][b])
    x = data["x"][b, :n]
    idx = int(data["play"][b])
    H = hands_of(x[:, 3:])[:, :, 1]  # (n, 2) the hands' y
    dH = np.diff(H, axis=0)
    push = np.argmax(np.abs(dH), axis=1)
    r = np.arange(n - 1)
    true = dH[r, push]
    tf = hands_of(net.forward(x[None], index=idx)["y"][0, :, 3:])[:, :, 1]
    v_tf = (tf[:-1] - H[:-1])[r, push] * np.sign(true)
    cl = hands_of(net.forward(x[None], index=idx, mix=arm_mix(1.0))["y"][0, :, 3:])[:, :, 1]
    prev = np.concatenate([H[:1], cl[:-2]])  # the closed loop's input at t is its output of t - 1
    v_cl = np.abs((cl[:-1] - prev)[r, push])
    v = np.abs(true)
    pk = np.array([t for t in range(1, n - 2) if v[t] >= min_step and v[t] >= v[t - 1]
                   and v[t] >= v[t + 1]], dtype=int)  # fmt: skip
    return {"t": pk, "tutor": v[pk], "teacher_forced": v_tf[pk], "closed_loop": v_cl[pk]}


def seen_ball_generation(net, *, seed: int = 0, world: hum.WorldParams = WORLD, plays=None,
                         n_steps=None):  # fmt: skip
    """The diagnosis of the closed loop through the ball: generation from each learned PB in
    the world of its play's demonstration (seed ``seed + k``, the ball where the tutor had it),
    with the ball the network *sees* either the world's (as in :func:`generate`) or the
    demonstration's, replayed, while its arm predictions drive the robot in both.

    The second is the condition of training (the ball inputs always come from the
    demonstration): if the robot plays with the demonstration's ball but not with the world's,
    the network's arms follow the ball it sees, and the world, whose ball moves only when the
    arms move it, does not drive them. ``plays``: the two chains (default ``PLAYS``);
    ``n_steps``: run only each play's first steps (default its whole demonstration).

    Returns a dict with ``rolls`` (play 1's crossings) and ``grasps`` and ``lands`` (play 2's),
    each ``[world's ball, demonstration's ball]``, and ``lengths`` (the demonstrations').
    """
    chains = list((PLAYS if plays is None else dict(plays)).values())
    if len(chains) != len(PLAYS):
        raise ValueError(f"plays must name {len(PLAYS)} plays (roll, lift), got {len(chains)}")
    out, lengths = {}, []
    for k, chain in enumerate(chains):
        d = tutor.demonstrations(chain, 1, config.rng(seed + k), obj="ball", world_params=world)
        seen = perception(d)[0]
        T = int(d.mask[0].sum()) if n_steps is None else min(int(n_steps), int(d.mask[0].sum()))
        lengths.append(T)
        w = hum.HumanoidWorld(2, obj="ball", object_xy=np.repeat(d.object_xy, 2, axis=0),
                              params=world)  # fmt: skip
        env = L.HumanoidEnv(w, sense="ball")
        st = net.initial_state(0, 2, pb=np.repeat(net.pb[k : k + 1], 2, axis=0))
        counts = {e: np.zeros(2, int) for e in ("cross", "grasp", "land")}
        for t in range(T):
            x = env.sense().copy()
            x[1, :3] = seen[t, :3]  # robot 1 sees the demonstration's ball
            y, st = net.step(x, st)
            ev = env.step(L.arm_targets(y[:, 3:]))
            for e in counts:
                counts[e] += np.asarray(ev[e], dtype=int)
        if k == 0:
            out["rolls"] = counts["cross"].tolist()
        else:
            out["grasps"], out["lands"] = counts["grasp"].tolist(), counts["land"].tolist()
    out["lengths"] = lengths
    return out


# ---------------------------------------------------------------------------------------------
# on-robot data: the tutor corrects the states the robot itself reaches (DAgger-style)
# ---------------------------------------------------------------------------------------------
def recovery_chain(play: int, ball_y: float, held: bool, stroke=None) -> list:
    """The tutor's continuation of play ``play`` from a state the robot reached (our choice).

    Play 1: ``ball_ready`` with the hand on the centre's side of the ball as the pusher (the
    right hand if the ball lies at ``y <= 0``, as in the demonstration), then strokes
    alternating from there, twelve of them (``stroke``: the roll primitives' parameters, e.g.
    ``CARRY_STROKE``; default theirs). Play 2: a held ball is dropped first, then
    ``approach``, ``grasp``, ``lift``, ``drop_ball`` six times. Either way the tutor plans
    every segment from the world as it is (where the ball and the hands really are).
    """
    if play == 0:
        left = bool(ball_y > 0.0)
        rolls = ["roll_right", "roll_left"] if left else ["roll_left", "roll_right"]
        if stroke is not None:
            rolls = [(r, dict(stroke)) for r in rolls]
        return [("ball_ready", {"pusher": "left" if left else "right"})] + rolls * 6
    return (["drop_ball"] if held else []) + LIFT


def corrections(net, n_steps: int, handovers=HANDOVERS, *, seed: int = 0,
                world: hum.WorldParams = WORLD, stroke=None, plays=(0, 1)) -> dict:  # fmt: skip
    """On-robot corrections of the network's closed loop (the DAgger step; our choice).

    For each play ``k`` and each hand-over step ``h`` of ``handovers``: the network acts from
    play ``k``'s learned PB in a world of its own (the ball jittered around its default place,
    ``config.rng(seed)``), sensing that world, for ``h`` steps; then the tutor takes over from
    the state the robot reached and continues the play (:func:`recovery_chain`, planned from
    where the ball and the hands are) up to ``n_steps``. The recorded 11-D perception is a
    sequence whose first ``h`` steps are the robot's own (inputs only: ``mask`` 0 there) and
    whose targets from step ``h`` on are what the tutor did from there. ``stroke``: the
    tutor's roll parameters (:func:`recovery_chain`); ``plays``: the plays corrected (0 roll,
    1 lift; default both).

    Returns a dict like :func:`play_data`'s (``x``, ``mask``, ``play``, ``lengths``) with
    ``handover`` (B,) and ``events`` (the tutor's ``cross``, ``grasp``, ``land`` after the
    hand-over, (B,) counts).
    """
    hs = np.atleast_1d(np.asarray(handovers))
    n_steps = int(n_steps)
    if hs.ndim != 1 or hs.dtype.kind not in "iu" or (hs < 0).any() or (hs >= n_steps - 1).any():
        raise ValueError(
            f"handovers must be step counts in [0, n_steps - 1) = [0, {n_steps - 1}), got "
            f"{handovers!r}"
        )
    which = [int(k) for k in plays]
    if not which or any(k not in (0, 1) for k in which):
        raise ValueError(f"plays must name plays 0 (roll) and/or 1 (lift), got {plays!r}")
    rng = config.rng(seed)
    xs, ms, plays, hand, ev = [], [], [], [], {e: [] for e in ("cross", "grasp", "land")}
    for k in which:
        for h in hs.tolist():
            xy = np.asarray(hum.DEFAULT_OBJECT_XY, float) + np.clip(
                rng.normal(0.0, 1.0, 2), -2.5, 2.5) * 0.005  # fmt: skip
            w = hum.HumanoidWorld(1, obj="ball", object_xy=xy[None], params=world)
            env = L.HumanoidEnv(w, sense="ball")
            st = net.initial_state(0, 1, pb=net.pb[k : k + 1])
            x = np.zeros((n_steps, N_X))
            for t in range(h):
                x[t] = env.sense()[0]
                y, st = net.step(x[t : t + 1], st)
                env.step(L.arm_targets(y[:, 3:]))
            chain = recovery_chain(k, float(w.obj_pos[0, 1]), bool(w.held[0]), stroke)
            plan = tutor.plan_demonstrations(chain, 1, rng, obj="ball", world_params=world)
            policy = tutor.TutorPolicy(plan)
            policy.reset(w)
            counts = dict.fromkeys(ev, 0)
            for t in range(h, n_steps):
                x[t] = env.sense()[0]
                e = env.step(policy.act(t - h))
                for name in counts:
                    counts[name] += int(np.asarray(e[name])[0])
            m = (np.arange(n_steps) > h).astype(float)
            xs.append(x)
            ms.append(m)
            plays.append(k)
            hand.append(h)
            for name in ev:
                ev[name].append(counts[name])
    mask = np.array(ms)
    return {"x": np.array(xs), "mask": mask, "play": np.array(plays),
            "lengths": np.full(len(xs), n_steps), "handover": np.array(hand),
            "events": {e: np.array(v) for e, v in ev.items()}}  # fmt: skip


def dagger(net, data: dict, rounds: int, epochs: int, lr: float, *, beta: float = 0.0,
           clip=CLIP, handovers=HANDOVERS, seed: int = 0, world: hum.WorldParams = WORLD,
           stroke=None, progress=None):  # fmt: skip
    """Train on the states the robot itself reaches (DAgger-style; our choice, see the module
    docstring): ``rounds`` times, collect :func:`corrections` from the current network
    (``seed + 100 + r`` in round ``r``), add them to the demonstrations and the earlier
    rounds' corrections, and continue training for ``epochs`` Adam epochs at step ``lr``
    (arm inputs ``beta`` of the own prediction, :func:`arm_mix`; gradient norm clipped at
    ``clip``). ``net`` is changed in place. Returns ``(history, aggregated)``: the loss per
    epoch and the training data of the last round (``x``, ``mask``, ``play``: demonstrations
    first, then the corrections), with the corrections' ``handover``, ``play_c``, ``round``
    and ``tutor_events`` ((n, 3) counts of cross, grasp, land after the hand-over)."""
    if int(rounds) < 0 or int(epochs) < 0:
        raise ValueError(f"rounds and epochs must be >= 0, got {rounds!r}, {epochs!r}")
    T = data["x"].shape[1]
    agg = {"x": [data["x"]], "mask": [data["mask"]], "play": [data["play"]]}
    hist = []
    cb = None
    if progress is not None:

        def cb(epoch, loss, bar=progress):
            bar.update(1)

    kw = {"mix": arm_mix(beta)} if beta > 0 else None
    made = {"handover": [], "play_c": [], "round": [], "tutor_events": []}
    for r in range(int(rounds)):
        c = corrections(net, T, handovers, seed=seed + 100 + r, world=world, stroke=stroke)
        for key in agg:
            agg[key].append(c[key])
        made["handover"].append(c["handover"])
        made["play_c"].append(c["play"])
        made["round"].append(np.full(c["play"].size, r))
        made["tutor_events"].append(
            np.stack([c["events"][e] for e in ("cross", "grasp", "land")], 1)
        )
        x, m = np.concatenate(agg["x"]), np.concatenate(agg["mask"])
        batch = nn.Batch(x[:, :-1], x[:, 1:], m[:, 1:], index=np.concatenate(agg["play"]))
        opt = nn.Adam(lr, clip=clip)
        hist.append(nn.fit(net, batch, opt, int(epochs), loss_kwargs=kw, callback=cb))
    out = {key: np.concatenate(v) for key, v in agg.items()}
    for key, v in made.items():
        out[key] = np.concatenate(v) if v else np.zeros((0, 3) if key == "tutor_events" else 0, int)
    return (np.concatenate(hist) if hist else np.zeros(0)), out


def pb_separation(pb_learned: np.ndarray, pb_recognised: np.ndarray, play: np.ndarray) -> float:
    """Distance between the learned PBs over the spread of the recognised ones around them
    (mean distance of each recognised PB from its own play's learned PB)."""
    d = float(np.linalg.norm(pb_learned[0] - pb_learned[1]))
    spread = float(np.mean(np.linalg.norm(pb_recognised - pb_learned[play], axis=1)))
    return d / max(spread, 1e-12)


# ---------------------------------------------------------------------------------------------
# generation in the world
# ---------------------------------------------------------------------------------------------
def ball_world(B: int, world: hum.WorldParams = WORLD) -> L.HumanoidEnv:
    """``B`` humanoids with the ball at the default place, sensing the 11-D ball perception."""
    return L.HumanoidEnv(hum.HumanoidWorld(B, obj="ball", params=world), sense="ball")


def generate(net, pb: np.ndarray, n_steps: int, world: hum.WorldParams = WORLD):
    """Closed loop through the world from each PB row: returns the episode (B = len(pb))."""
    pb = np.atleast_2d(pb)
    agent = L.humanoid_agent(net, sense="ball", pb=pb)
    return L.run(agent, ball_world(pb.shape[0], world), n_steps)


def play_events(ep, n_steps=None) -> dict:
    """The world's counts per robot: ``rolls`` (cross events), ``grasps``, ``lands``; with
    ``n_steps`` (an int or one per robot) only the events of each robot's first steps."""
    ev = {"rolls": "cross", "grasps": "grasp", "lands": "land"}
    if n_steps is None:
        return {k: ep.count(e) for k, e in ev.items()}
    B = np.asarray(ep.events["cross"]).shape[0]
    n = np.broadcast_to(np.asarray(n_steps, dtype=int), (B,))
    T = np.asarray(ep.events["cross"]).shape[1]
    upto = np.arange(T)[None, :] < n[:, None]
    return {k: (np.asarray(ep.events[e]) & upto).sum(axis=1) for k, e in ev.items()}


def matches(counts: dict, play: int, demo: dict) -> np.ndarray:
    """Did each robot play ``play`` (0 roll, 1 lift)? Within one of the demonstration's mean
    count of its own events, and none of the other play's (a grasp in play 1, a roll in play 2)."""
    if play == 0:
        want = np.mean(demo["cross"])
        return (np.abs(counts["rolls"] - want) <= 1) & (counts["grasps"] == 0)
    want_g, want_l = np.mean(demo["grasp"]), np.mean(demo["land"])
    return (
        (np.abs(counts["grasps"] - want_g) <= 1)
        & (np.abs(counts["lands"] - want_l) <= 1)
        & (counts["rolls"] == 0)
    )


# ---------------------------------------------------------------------------------------------
# recognition and the switch
# ---------------------------------------------------------------------------------------------
def recognition_starts(net, starts=REC_STARTS) -> np.ndarray:
    """The start PBs of recognition, shape (S, n_pb): ``"neutral"`` is the PB 0.5 in every
    unit, ``"learned"`` every learned PB of ``net`` (in the order of its plays)."""
    rows = []
    for name in starts:
        if name == "neutral":
            rows.append(np.full((1, net.n_pb), 0.5))
        elif name == "learned":
            rows.append(np.asarray(net.pb, float))
        else:
            raise ValueError(f"a recognition start is 'neutral' or 'learned', got {name!r}")
    if not rows:
        raise ValueError("recognition needs at least one start")
    return np.concatenate(rows)


def vision_errors(net, x: np.ndarray, mask: np.ndarray, pb: np.ndarray) -> np.ndarray:
    """Each sequence's vision-only prediction error (the loss recognition descends: ball dims
    counted, joints from the own prediction) with its PB held at ``pb`` (B, n_pb). Shape (B,)."""
    pb = np.clip(np.asarray(pb, float), 1e-12, 1.0 - 1e-12)
    out = np.empty(x.shape[0])
    for b in range(x.shape[0]):
        batch = nn.Batch(x[b : b + 1, :-1], x[b : b + 1, 1:], mask[b : b + 1, 1:])
        rho = np.log(pb[b : b + 1] / (1.0 - pb[b : b + 1]))
        # the loss before the first update is the error at ``pb`` (the update is discarded)
        _, hist = net.regress_pb(batch, mask=VISION, iterations=1, lr=1.0, rho_init=rho)
        out[b] = hist[0]
    return out


def recognise(net, x: np.ndarray, mask: np.ndarray, iterations: int, lr: float, *,
              starts=REC_STARTS, return_errors: bool = False):  # fmt: skip
    """PB regression from vision only (ball dims count, joints from the own prediction).

    The search runs ``iterations`` Adam steps from each start PB of ``starts``
    (:func:`recognition_starts`; default ``REC_STARTS``, our choice) and keeps, per sequence,
    the result whose vision-only prediction error (:func:`vision_errors`) is lowest.

    Returns ``(pb (B, 2), path (iterations + 1, B, 2), guess (B,))`` with ``path`` the search
    path of the kept start and ``guess`` the play whose learned PB is nearest; with
    ``return_errors`` also ``(errors (S, B), kept (B,))``: each start's final error and the
    index of the kept start.
    """
    batch = nn.Batch(x[:, :-1], x[:, 1:], mask[:, 1:])
    p0 = recognition_starts(net, starts)
    B = x.shape[0]
    pbs, paths, errs = [], [], []
    for p in p0:
        rho0 = np.broadcast_to(np.log(p / (1.0 - p)), (B, net.n_pb)).copy()
        pb, _, path = net.regress_pb(batch, mask=VISION, iterations=iterations, lr=lr,
                                     optimizer="adam", rho_init=rho0, return_path=True)  # fmt: skip
        pbs.append(pb)
        paths.append(path)
        errs.append(vision_errors(net, x, mask, pb))
    errs = np.array(errs)
    kept = errs.argmin(axis=0)  # ties: the earlier start
    cols = np.arange(B)
    pb = np.stack(pbs)[kept, cols]
    path = np.stack(paths)[kept, :, cols].transpose(1, 0, 2)
    d = np.linalg.norm(pb[:, None, :] - net.pb[None], axis=-1)
    out = (pb, path, d.argmin(axis=1))
    return out + (errs, kept) if return_errors else out


def toward_centre(at_step: int, nudge: float = NUDGE, *, kind: str = PERTURBATION):
    """A hook that moves the ball toward the centre line y = 0 at ``at_step`` (Tani 2014,
    §III-A: a slight unexpected shift of the ball toward the centre).

    ``kind`` (default ``PERTURBATION``, our choice): ``"centre_rest"`` places it on the centre line
    (x kept) at rest; ``"shift_stop"`` moves it ``nudge`` m toward the line (never past it) and
    stops it; ``"shift"`` moves it so and keeps its velocity."""
    if kind not in PERTURBATIONS:
        raise ValueError(f"kind must be one of {PERTURBATIONS}, got {kind!r}")

    def fn(world):
        y = world.obj_pos[:, 1]
        if kind == "centre_rest":
            world.displace_ball(to=np.stack([world.obj_pos[:, 0], np.zeros_like(y)], axis=1))
            return
        dy = -np.sign(y) * np.minimum(np.abs(y), nudge)
        off = np.stack([np.zeros_like(dy), dy], axis=1)
        # ``displace_ball`` sets the velocity it is given (zero without one)
        v = world.obj_vel[:, :2].copy() if kind == "shift" else None
        world.displace_ball(off, velocity=v)

    return L.perturb(at_step, fn, name=f"ball toward centre ({kind})")


def perturbation_errors(net, kind: str, perturb_at, n_steps: int, *, window: int = 30,
                        world: hum.WorldParams = WORLD) -> dict:  # fmt: skip
    """The diagnosis that chose ``PERTURBATION``: what the regression would see after a perturbation.

    The robot plays from play 1's learned PB held fixed (an online regressor that cannot move:
    one plain-gradient pass a step at ε = 1e-12), in the ball world, perturbed at ``perturb_at`` by
    :func:`toward_centre` of ``kind`` (``None``: not perturbed). At every step the window's
    vision error (:meth:`~seqbook.nn.OnlinePBRegressor.window_loss`, the loss the regression
    descends) is evaluated under each learned PB. Returns a dict with ``errors`` (n_steps,
    n_plays; ``nan`` at step 0), ``cross`` and ``grasp`` (n_steps,) bool and ``ball``
    (n_steps, 3) [m]. The regression can only move to play 2's PB where its error is the lower.
    """
    if kind not in PERTURBATIONS:
        raise ValueError(f"kind must be one of {PERTURBATIONS}, got {kind!r}")
    reg = nn.OnlinePBRegressor(net, window=window, passes=1, lr=1e-12, mask=VISION,
                               optimizer="sgd", pb_init=net.pb[0])  # fmt: skip
    env = ball_world(1, world)
    hook = None if perturb_at is None else toward_centre(int(perturb_at), kind=kind)
    if hook is not None:
        hook.start(env, None)
    n_steps = int(n_steps)
    errors = np.full((n_steps, net.pb.shape[0]), np.nan)
    cross, grasp = np.zeros(n_steps, bool), np.zeros(n_steps, bool)
    ball = np.zeros((n_steps, 3))
    for t in range(n_steps):
        if hook is not None:
            hook.before_step(t, env, None)
        x = env.sense()
        errors[t] = [reg.window_loss(x, pb=p) for p in net.pb]
        _, y = reg.step(x)
        ev = env.step(L.arm_targets(y[:, 3:]))
        cross[t], grasp[t] = bool(np.asarray(ev["cross"])[0]), bool(np.asarray(ev["grasp"])[0])
        ball[t] = env.world.obj_pos[0]
    return {"errors": errors, "cross": cross, "grasp": grasp, "ball": ball}


def play2_explains(errors: np.ndarray, perturb_at: int, lo: int = 10, hi: int = 40) -> float:
    """Share of the steps ``perturb_at + lo`` .. ``perturb_at + hi - 1`` at which the window's
    vision error under play 2's PB is below that under play 1's (``errors`` of
    :func:`perturbation_errors`): the criterion ``PERTURBATION`` was chosen by."""
    e = np.asarray(errors)[int(perturb_at) + lo : int(perturb_at) + hi]
    if e.shape[0] == 0:
        raise ValueError("no steps in the range: run perturbation_errors for longer")
    return float(np.mean(e[:, 1] < e[:, 0]))


def switching_run(net, n_steps: int, *, window=30, passes=50, lr=0.1, perturb_at=PERTURB_AT,
                  nudge=NUDGE, kind=PERTURBATION, pb_init=None, dead_band=0.0):  # fmt: skip
    """Play 1 with online PB regression from vision, the robot acting on the prediction.

    ``perturb_at=None`` runs without the perturbation (:func:`toward_centre` of ``kind``);
    ``pb_init`` (default play 1's learned PB); ``dead_band`` (default 0: none) the window error
    below which the PB is left as it is (:class:`~seqbook.nn.OnlinePBRegressor`;
    ``DEAD_BAND_MEASURED`` is the level measured on the robot's own play, not adopted).
    Returns ``(episode, verdict)`` with ``verdict = {"switched", "delay", "nearer_2"}``.
    """
    pb0 = net.pb[0] if pb_init is None else np.asarray(pb_init, float)
    reg = nn.OnlinePBRegressor(net, window=window, passes=passes, lr=lr, mask=VISION,
                               optimizer="adam", pb_init=pb0, dead_band=dead_band)  # fmt: skip
    hooks = [] if perturb_at is None else [toward_centre(perturb_at, nudge, kind=kind)]
    ep = L.run(L.humanoid_agent(reg, sense="ball"), ball_world(1), n_steps, hooks=hooks)
    return ep, switch_verdict(ep, net.pb, perturb_at)


def watched_regression(net, x: np.ndarray, *, window=30, passes=50, lr=0.05, pb_init=None,
                       dead_band=0.0):  # fmt: skip
    """The control of the switching runs: the same online regression (from vision, starting at
    play 1's learned PB) *watching* recorded perception ``x`` (B, T, 11), e.g. the tutor
    rolling the ball, instead of the robot's own play. Returns the PB per step, (B, T, 2).

    If the PB stays nearer play 1's while the tutor rolls, the regression is sound and a PB
    that leaves play 1 in the robot's own run is driven by what the robot does. ``dead_band``
    as in :func:`switching_run` (per stream)."""
    x = np.asarray(x, dtype=float)
    if x.ndim != 3 or x.shape[2] != N_X:
        raise ValueError(f"x must have shape (B, T, {N_X}), got {x.shape}")
    pb0 = net.pb[0] if pb_init is None else np.asarray(pb_init, float)
    reg = nn.OnlinePBRegressor(net, window=window, passes=passes, lr=lr, mask=VISION,
                               optimizer="adam", pb_init=pb0, dead_band=dead_band)  # fmt: skip
    return np.stack([reg.step(x[:, t])[0] for t in range(x.shape[1])], axis=1)


def own_play_errors(net, n_runs: int = N_OWN_PLAY, n_steps: int = 200, *, seed: int = 0,
                    window: int = 30, world: hum.WorldParams = WORLD) -> dict:  # fmt: skip
    """The window's vision error on the robot's own unperturbed play 1 (the dead band's level).

    ``n_runs`` times the robot acts on play 1's learned PB held fixed (no regression) for
    ``n_steps`` in the ball world, the ball's start jittered as the tutor's demonstrations jitter
    it (s.d. 5 mm, clipped at 2.5 s.d.; ``config.rng(seed + 1000)``), and at every step the
    window's vision error under ξ1 is recorded (:meth:`~seqbook.nn.OnlinePBRegressor.window_loss`,
    the loss the regression descends). Returns a dict with ``errors`` (n_runs, n_steps; ``nan``
    at step 0), ``rolls`` and ``grasps`` (n_runs,) and ``kept`` (n_runs,) bool: the runs in
    which the robot plays play 1 (at least 2 crossings, :func:`kept_rolling`'s floor, no grasp).
    """
    rng = config.rng(seed + 1000)
    n_runs, n_steps = int(n_runs), int(n_steps)
    errors = np.full((n_runs, n_steps), np.nan)
    rolls, grasps = np.zeros(n_runs, int), np.zeros(n_runs, int)
    for r in range(n_runs):
        xy = np.asarray(hum.DEFAULT_OBJECT_XY, float) + np.clip(
            rng.normal(0.0, 1.0, 2), -2.5, 2.5) * 0.005  # fmt: skip
        w = hum.HumanoidWorld(1, obj="ball", object_xy=xy[None], params=world)
        env = L.HumanoidEnv(w, sense="ball")
        reg = nn.OnlinePBRegressor(net, window=window, passes=1, lr=1e-12, mask=VISION,
                                   optimizer="sgd", pb_init=net.pb[0])  # fmt: skip
        for t in range(n_steps):
            x = env.sense()
            errors[r, t] = reg.window_loss(x, pb=net.pb[0])
            _, y = reg.step(x)
            ev = env.step(L.arm_targets(y[:, 3:]))
            rolls[r] += int(np.asarray(ev["cross"])[0])
            grasps[r] += int(np.asarray(ev["grasp"])[0])
    kept = (rolls >= 2) & (grasps == 0)
    return {"errors": errors, "rolls": rolls, "grasps": grasps, "kept": kept}


def jittered_generation(net, data: dict, n_starts: int = N_OWN_PLAY, *, seed: int = 0,
                        world: hum.WorldParams = WORLD) -> dict:  # fmt: skip
    """How marginal is generation? (session 14; a diagnosis, no claim.) The closed loop from each
    learned PB, as in ``run``'s generation, from the default ball start and from ``n_starts``
    starts jittered as the tutor's demonstrations jitter it (s.d. 5 mm, clipped at 2.5 s.d.;
    ``config.rng(seed + 1000)``, the draws of :func:`own_play_errors`), each play over its
    demonstrated length and judged by :func:`matches`. Returns ``xy`` (S, 2) the starts (the
    default first), ``counts`` (per play a dict of (S,) event counts) and ``matched`` (2, S)."""
    rng = config.rng(seed + 1000)
    xy = [np.asarray(hum.DEFAULT_OBJECT_XY, float)]
    for _ in range(int(n_starts)):
        xy.append(np.asarray(hum.DEFAULT_OBJECT_XY, float) + np.clip(
            rng.normal(0.0, 1.0, 2), -2.5, 2.5) * 0.005)  # fmt: skip
    xy = np.array(xy)
    S, K = len(xy), len(PLAYS)
    gen_len = [int(np.rint(data["lengths"][data["play"] == k].mean())) for k in range(K)]
    pb = np.repeat(net.pb[:K], S, axis=0)  # play k's rows k S .. (k + 1) S - 1
    w = hum.HumanoidWorld(K * S, obj="ball", object_xy=np.tile(xy, (K, 1)), params=world)
    ep = L.run(L.humanoid_agent(net, sense="ball", pb=pb), L.HumanoidEnv(w, sense="ball"),
               data["x"].shape[1])  # fmt: skip
    c = play_events(ep, np.repeat(gen_len, S))
    counts, matched = [], []
    for k in range(K):
        ck = {e: v[k * S : (k + 1) * S] for e, v in c.items()}
        demo = {e: v[data["play"] == k] for e, v in data["events"].items()}
        counts.append(ck)
        matched.append(matches(ck, k, demo))
    return {"xy": xy, "counts": counts, "matched": np.array(matched)}


def dead_band_level(own: dict, percentile: float = DEAD_BAND_PERCENTILE):
    """The dead band: ``percentile`` of the window errors of :func:`own_play_errors`' kept runs
    (``None`` if the robot rolled in none of them)."""
    e = np.asarray(own["errors"])[np.asarray(own["kept"], bool)]
    e = e[np.isfinite(e)]
    return float(np.percentile(e, percentile)) if e.size else None


def switch_verdict(ep, pb_learned: np.ndarray, perturb_at) -> dict:
    """Switched out of play 1: the PB nearer play 1's learned PB than play 2's at ``perturb_at``
    (0 if None; a PB already nearer play 2's before the nudge has not been switched by it),
    nearer play 2's at the end, and a grasp in the world after ``perturb_at``. ``delay``: steps
    from ``perturb_at`` until the PB first became nearer play 2's (None if never)."""
    pb = ep.agent["pb"][0]  # (T, 2)
    d = np.linalg.norm(pb[:, None, :] - pb_learned[None], axis=-1)
    nearer_2 = d[:, 1] < d[:, 0]
    t0 = 0 if perturb_at is None else int(perturb_at)
    grasp = bool(np.asarray(ep.events["grasp"])[0, t0:].any())
    after = np.flatnonzero(nearer_2[t0:])
    delay = int(after[0]) if after.size else None
    in_play_1 = bool(not nearer_2[t0])
    return {"switched": bool(in_play_1 and nearer_2[-1] and grasp), "delay": delay,
            "grasp": grasp, "nearer_2": nearer_2, "in_play_1": in_play_1}  # fmt: skip


def kept_rolling(ep, verdict: dict, min_rolls: int = 2) -> bool:
    """The unperturbed control kept playing play 1: no switch, no grasp, the PB nearer play 1's
    at the end, and at least ``min_rolls`` rolls (``cross`` events) in the world — a robot that
    stops playing altogether has not "kept" its play."""
    rolls = int(ep.count("cross")[0])
    return bool(
        not verdict["switched"]
        and not verdict["grasp"]
        and not verdict["nearer_2"][-1]
        and rolls >= min_rolls
    )


# ---------------------------------------------------------------------------------------------
# the whole experiment
# ---------------------------------------------------------------------------------------------
#: the training of ``book`` and ``paper``: the paper's 50 000 epochs, in stages of our choice
#: (teacher-forced, then the arms half and last wholly fed back; see the module docstring).
#: ``book`` trains the same since session 11 (our choice): the paper's epochs fit the book
#: budget (the whole ``book`` run about 5 CPU-min), and they give the network whose own strokes
#: regenerate most of play 1 (9 crossings of 11, where 26 000 epochs give 0)
PAPER_SCHEDULE = [(5000, 0.01), (10000, 0.003), (10000, 0.001), (15000, 0.001, ARM_BETA),
                  (10000, 1e-4, 1.0, CLIP)]  # fmt: skip
#: ``quick``'s training (our choice, session 12): the first stages of ``PAPER_SCHEDULE`` cut to
#: 6 000 epochs (about 35 CPU s), so that the chapter at ``quick`` (at most 1.5 CPU-min; measured
#: 65 s) shows a network that has learned something. Measured (seed 0): teacher-forced RMSE
#: 0.0082, closed-loop arm RMSE 0.013 / 0.011, PB separation 5.3, recognition 2/2, play 2
#: regenerated in the world (6 grasps, 5 lands), play 1 not (the hands move, the ball is never
#: touched), no switch, the control not rolling. The 70 epochs used before learned nothing (RMSE
#: 0.066, both learned PBs at (0.45, 0.5), separation 0.18, no event in the world). Not the
#: book's numbers (module docstring, "``quick`` since session 12").
QUICK_SCHEDULE = [(2000, 0.01), (2000, 0.003), (1000, 0.001, ARM_BETA), (1000, 1e-4, 1.0, CLIP)]
#: the finishing stages after ``PAPER_SCHEDULE`` at ``book`` and ``paper`` (:func:`finish`; session
#: 14, our choice): none. The candidates measured for play 1's slow strokes, by the rule written
#: before their runs, are in the module docstring ("Session 14"); none kept play 2.
FINISH = ()
#: ``book``'s schedule until session 10 (26 000 epochs; measured, replaced by ``PAPER_SCHEDULE``)
BOOK_SCHEDULE_26K = [(2000, 0.01), (4000, 0.003), (4000, 0.001), (6000, 0.001, ARM_BETA),
                     (4000, 0.0003, ARM_BETA), (6000, 1e-4, 1.0, CLIP)]  # fmt: skip


def _settings(scale: str) -> dict:
    s = config.by_scale(
        dict(n_demo=1, n_new=1, schedule=QUICK_SCHEDULE, finish=(), rec_iter=60, dagger=NO_DAGGER,
             T_switch=120, perturb_at=PERTURB_AT, passes=10, window=30, windows=[10, 30, 60]),
        dict(n_demo=1, n_new=3, schedule=PAPER_SCHEDULE, finish=FINISH, dagger=NO_DAGGER,
             rec_iter=150, T_switch=200, perturb_at=PERTURB_AT, passes=50, window=30,
             windows=[10, 30, 60]),
        dict(n_demo=1, n_new=5, schedule=PAPER_SCHEDULE, finish=FINISH, dagger=NO_DAGGER,
             rec_iter=500, T_switch=260, perturb_at=PERTURB_AT, passes=50, window=30,
             windows=[10, 30, 60]),
        scale,
    )  # fmt: skip
    return s


def run(scale: str = "book", seed: int = 0, progress: bool = True) -> Result:
    """All measurements of chapter 08 at ``scale`` (see the module docstring).

    ``quick`` trains 6 000 epochs (``QUICK_SCHEDULE``) and runs every code path with small budgets
    (under a CPU-minute); ``book`` and ``paper`` train
    the published 50 000 Adam epochs (``PAPER_SCHEDULE``; ``paper`` searches and switches
    longer and recognises more new demonstrations).
    """
    scale = config.check_scale(scale)
    s = _settings(scale)
    epochs = sum(st[0] for st in s["schedule"]) + s["dagger"]["rounds"] * s["dagger"]["epochs"]
    epochs += sum(int(st["epochs"]) for st in s["finish"])
    n_stages = 5 + len(s["windows"])
    bar = None
    if progress:
        from tqdm import tqdm  # text on stderr: it shows in a notebook and in its export

        bar = tqdm(total=epochs + n_stages, desc="tani2014_rnnpb", unit="step", mininterval=1.0)

    def done(stage):
        if bar is not None:
            bar.update(1)
            bar.set_postfix_str(stage)

    res = Result()
    # the diagnosis: play 1's tutor commands replayed with the ball a few mm off, without and
    # with palms (the hands' shape decides whether a play is reproducible by its commands)
    shift = np.linspace(-0.01, 0.01, 11)
    shifts = np.concatenate([np.c_[shift, 0 * shift], np.c_[0 * shift, shift]])
    replay = {p: replay_rolls(shifts, palm=p, seed=seed) for p in (0.0, PALM)}
    data = play_data(s["n_demo"], seed)
    if bar is not None:
        bar.set_postfix_str("training")
    net, hist = train(data, s["schedule"], seed, progress=bar if bar is not None else False)
    dg = s["dagger"]
    if bar is not None:
        bar.set_postfix_str("on-robot corrections")
    hist_dg, agg = dagger(net, data, dg["rounds"], dg["epochs"], dg["lr"], beta=dg["beta"],
                          handovers=dg["handovers"], seed=seed, progress=bar)  # fmt: skip
    hist = np.concatenate([hist, hist_dg])
    if bar is not None and s["finish"]:
        bar.set_postfix_str("finishing")
    hist = np.concatenate([hist] + [finish(net, data, st, progress=bar if bar is not None else False)
                                    for st in s["finish"]])  # fmt: skip
    res.metrics["train_rmse"] = open_loop_rmse(net, data)
    res.metrics["closed_loop_arm_rmse"] = closed_loop_arm_rmse(net, data)
    # the diagnosis of the slow strokes: the pushing hand's step at the tutor's flick peaks
    strokes = stroke_steps(net, data)
    res.metrics["stroke_peak_ratio"] = {
        k: float(np.mean(strokes[k] / strokes["tutor"])) for k in ("teacher_forced", "closed_loop")
    }

    # generation from each learned PB, judged in the world over its play's demonstrated length
    T = data["x"].shape[1]
    gen_len = np.array([int(np.rint(data["lengths"][data["play"] == k].mean()))
                        for k in range(len(PLAYS))])  # fmt: skip
    ep_gen = generate(net, net.pb, T)
    counts = play_events(ep_gen, gen_len)
    match = [bool(matches({k: v[i:i + 1] for k, v in counts.items()}, i,
                          {e: v[data["play"] == i] for e, v in data["events"].items()})[0])
             for i in range(len(PLAYS))]  # fmt: skip
    res.metrics["generation_play_match"] = match
    # the diagnosis: does the network roll the ball once the tutor has rolled it for a while?
    primed = primed_rolls(net, list(PRIMED), int(data["lengths"][0]) + 40, seed=seed)
    res.metrics["primed_extra_rolls"] = (primed["net"] - primed["hold"]).tolist()
    # the diagnosis: the same closed loop, seeing the demonstration's ball instead of the world's
    seen = seen_ball_generation(net, seed=seed)
    res.metrics["seen_ball_generation"] = {k: seen[k] for k in ("rolls", "grasps", "lands")}
    done("generation")

    # recognition of new demonstrations from vision only
    new = play_data(s["n_new"], seed + 10)
    pb_rec, path, guess, rec_err, rec_kept = recognise(
        net, new["x"], new["mask"], s["rec_iter"], lr=0.05, return_errors=True
    )
    res.metrics["recognition_accuracy"] = float(np.mean(guess == new["play"]))
    res.metrics["pb_separation"] = pb_separation(net.pb, pb_rec, new["play"])
    done("recognition")

    # the switch and its control
    kw = dict(window=s["window"], passes=s["passes"], lr=0.05, perturb_at=s["perturb_at"])
    ep_sw, v_sw = switching_run(net, s["T_switch"], **kw)
    res.metrics["switch_happened"] = v_sw["switched"]
    res.metrics["switch_delay_steps"] = v_sw["delay"] if v_sw["switched"] else None
    done("switch")
    ep_no, v_no = switching_run(net, s["T_switch"], **dict(kw, perturb_at=None))
    res.metrics["no_switch_without_perturbation"] = kept_rolling(ep_no, v_no)
    # the control of both: the same regression watching the tutor roll (a new demonstration)
    b1 = int(np.flatnonzero(new["play"] == 0)[0])
    n_w = min(int(new["lengths"][b1]), s["T_switch"])
    pb_w = watched_regression(net, new["x"][b1 : b1 + 1, :n_w], window=s["window"],
                              passes=s["passes"], lr=0.05)[0]  # fmt: skip
    d_w = np.linalg.norm(pb_w[:, None] - net.pb[None], axis=-1)
    res.metrics["watched_roll_nearer_1"] = float(np.mean(d_w[:, 0] < d_w[:, 1]))
    done("no perturbation")
    # measured, not adopted (session 13): the same two runs with a dead band at the level of the
    # robot's own unperturbed play
    own = own_play_errors(net, n_steps=s["T_switch"], seed=seed)
    level = dead_band_level(own)
    db = {"level": level, "switched": None, "delay": None, "kept_rolling": None}
    pb_db = pb_dbn = np.full((1, s["T_switch"], net.n_pb), np.nan)
    if level is not None:
        ep_db, v_db = switching_run(net, s["T_switch"], **dict(kw, dead_band=level))
        ep_dbn, v_dbn = switching_run(net, s["T_switch"], **dict(kw, perturb_at=None,
                                                                  dead_band=level))  # fmt: skip
        db.update(switched=v_db["switched"], delay=v_db["delay"] if v_db["switched"] else None,
                  kept_rolling=kept_rolling(ep_dbn, v_dbn))  # fmt: skip
        pb_db, pb_dbn = ep_db.agent["pb"], ep_dbn.agent["pb"]
    res.metrics["dead_band_switch"] = db
    done("dead band")
    sweep = []
    for w in s["windows"]:
        if w == s["window"]:
            sweep.append(v_sw["delay"] if v_sw["switched"] else None)
        else:
            _, v = switching_run(net, s["T_switch"], **dict(kw, window=w))
            sweep.append(v["delay"] if v["switched"] else None)
        done(f"window {w}")
    res.metrics["window_sweep"] = sweep
    if bar is not None:
        bar.close()

    res.arrays.update(
        history=hist,
        train_beta=np.concatenate(
            [np.full(st[0], st[2] if len(st) >= 3 else 0.0) for st in s["schedule"]]
            + [np.full(dg["rounds"] * dg["epochs"], dg["beta"])]
            + [
                np.full(int(st["epochs"]), dict(FINISH_DEFAULTS, **st)["beta"])
                for st in s["finish"]
            ]
        ),
        n_dagger_epochs=np.array(dg["rounds"] * dg["epochs"]),
        dagger_handover=agg["handover"],
        dagger_play=agg["play_c"],
        dagger_tutor_events=agg["tutor_events"],
        pb_learned=net.pb,
        demo_x=data["x"],
        demo_mask=data["mask"],
        demo_play=data["play"],
        gen_sensation=ep_gen.sensation,
        gen_prediction=ep_gen.agent["y"],
        gen_obj_pos=ep_gen.world["obj_pos"],
        gen_hands=ep_gen.world["hands"],
        gen_counts=np.array([counts["rolls"], counts["grasps"], counts["lands"]]),
        rec_pb=pb_rec,
        rec_path=path,
        rec_play=new["play"],
        rec_guess=guess,
        rec_starts=recognition_starts(net),
        rec_errors=rec_err,
        rec_kept=rec_kept,
        switch_sensation=ep_sw.sensation,
        switch_prediction=ep_sw.agent["y"],
        switch_pb=ep_sw.agent["pb"],
        switch_q=ep_sw.world["q"],
        switch_head=ep_sw.world["head"],
        switch_obj_pos=ep_sw.world["obj_pos"],
        switch_hands=ep_sw.world["hands"],
        switch_grasp=np.asarray(ep_sw.events["grasp"]),
        switch_cross=np.asarray(ep_sw.events["cross"]),
        noswitch_pb=ep_no.agent["pb"],
        noswitch_obj_pos=ep_no.world["obj_pos"],
        noswitch_cross=np.asarray(ep_no.events["cross"]),
        noswitch_grasp=np.asarray(ep_no.events["grasp"]),
        watched_pb=pb_w,
        own_play_errors=own["errors"],
        own_play_kept=own["kept"],
        deadband_pb=pb_db,
        deadband_noswitch_pb=pb_dbn,
        windows=np.array(s["windows"]),
        replay_shift=shift,
        replay_rolls_sphere=replay[0.0][0].reshape(2, -1),
        replay_rolls_palm=replay[PALM][0].reshape(2, -1),
        replay_rolls_tutor=np.array([replay[0.0][1], replay[PALM][1]]),
        gen_length=gen_len,
        primed_steps=primed["n_primed"],
        primed_rolls_net=primed["net"],
        primed_rolls_hold=primed["hold"],
        primed_hands_y=primed["hands"],
        primed_ball_y=primed["ball"],
        primed_tutor_hands_y=primed["tutor_hands"],
        primed_tutor_ball_y=primed["tutor_ball"],
        perturb_at=np.array(s["perturb_at"]),
        stroke_t=strokes["t"],
        stroke_tutor=strokes["tutor"],
        stroke_teacher_forced=strokes["teacher_forced"],
        stroke_closed_loop=strokes["closed_loop"],
    )
    res.model = net  # the trained network, for the chapter's own explorations
    _add_claims(res)
    return res


def _add_claims(res: Result) -> None:
    m = res.metrics
    res.add_claim(
        "The RNNPB learns both plays to a small output error",
        f"RMSE < {RMSE_PAPER}",
        round(m["train_rmse"], 5),
        m["train_rmse"] < RMSE_PAPER,
        id="train_rmse_small",
        source="Tani 2014, §III-A",
        criterion=f"final RMSE over the 11 outputs < {RMSE_PAPER}",
    )
    res.add_claim(
        "The two plays get clearly different PB vectors",
        "a different PB vector for each play",
        round(m["pb_separation"], 2),
        m["pb_separation"] > SEPARATION_MIN,
        id="pb_separated",
        source="Tani 2014, §III-A",
        criterion=f"‖pb₁ − pb₂‖ / spread of recognised PBs > {SEPARATION_MIN}",
    )
    res.add_claim(
        "From each learned PB the robot regenerates its play in the world",
        "both plays regenerated",
        m["generation_play_match"],
        all(m["generation_play_match"]),
        id="generation_reproduces_plays",
        source="Tani 2014, §III-A",
        criterion="per play: its events (cross / grasp, land) within 1 of the demonstrations' "
        "and none of the other play's",
    )
    res.add_claim(
        "New demonstrations are recognised by PB regression from vision only",
        "recognition by PB regression",
        m["recognition_accuracy"],
        m["recognition_accuracy"] >= RECOGNITION_MIN,
        id="recognition_from_vision",
        source="Tani 2014, §II-A, §III-A",
        criterion=f"share classified to the nearest learned PB ≥ {RECOGNITION_MIN}",
    )
    res.add_claim(
        "A slight shift of the ball toward the centre switches the robot from rolling to grasping",
        "PB moves to play 2, the robot grasps",
        {"switched": m["switch_happened"], "delay": m["switch_delay_steps"]},
        m["switch_happened"],
        id="perturbation_switches",
        source="Tani 2014, §III-A, Fig. 4",
        criterion="PB nearer play 1's learned PB at the nudge, nearer play 2's at the end, "
        "and a grasp event after the nudge",
    )
    res.add_claim(
        "Without the nudge the robot keeps rolling",
        "one play generated stably",
        m["no_switch_without_perturbation"],
        m["no_switch_without_perturbation"],
        id="no_switch_unperturbed",
        source=OURS,
        criterion="the unperturbed run keeps rolling: ≥ 2 cross events, no grasp, PB nearer "
        "play 1's at the end",
    )
