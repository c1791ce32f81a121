"""Tasks and tutors: what the robots are taught, and the scripted teachers that show it.

================================  ==========================================================
``seqbook.tasks.primitives``       the humanoid's behaviour primitives (a registry) and the
                                   papers' tasks as primitive chains (``TASKS``)
``seqbook.tasks.tutor``            the humanoid tutor: ``plan_demonstrations``, the step-wise
                                   ``TutorPolicy``, ``demonstrations`` (Tani et al. 2008, 2014)
``seqbook.tasks.positions``        named object positions of the papers' experiments
``seqbook.tasks.objects``          tutors of the objects scene (point / push / hit; Tani 2014)
``seqbook.tasks.language``         the 18 two-word sentences and their word coding (Tani 2014)
``seqbook.tasks.markov``           continuous tutoring by a Markov chain over places (Tani 2014 §III-D)
``seqbook.tasks.mtrnn_tasks``      chapter 10's primitive chains and their judge (Tani 2014 §III-C)
``seqbook.tasks.minjerk``          minimum-jerk profiles and splines (Flash & Hogan 1985)
``seqbook.tasks.arm``              PUMA 560 trajectories (states ``[p; θ; τ]``)
``seqbook.tasks.araujo``           the trajectories of Araújo & Barreto (2002)
``seqbook.tasks.digits``           Hershey digit-writing demonstrations (Droniou et al. 2014)
``seqbook.tasks.lasa``             the LASA human handwriting set (Khansari-Zadeh & Billard 2011)
``seqbook.tasks.benchmarks``       the common tasks of chapter 13 (every model side by side)
================================  ==========================================================

``tasks`` sits above ``robots`` (a tutor acts in a world) and knows no network.
"""
