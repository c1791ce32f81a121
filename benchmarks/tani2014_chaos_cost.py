"""The cost of ``tani2014_chaos`` at ``paper`` scale, measured on paper-sized pieces and projected.

A paper-sized network (24 sequences × 20 transitions at speed 2/3, ≈ 2500 steps each; MTRNN with
100 coded I/O units, 30 fast, 30 slow) is built and trained for a few epochs; the per-epoch CPU
time, the closed-loop imagery, and the subnetwork MLE per step (100 samples) are timed with
``time.process_time`` (CPU seconds of this process: on a shared machine the wall time is longer,
the CPU time is what a quiet core needs). The projection of one network and of the whole protocol
(100 networks for each of the 3 tutored chains and the 2 τ_s values) follows from
``settings("paper")``::

    python benchmarks/tani2014_chaos_cost.py [--networks 2] [--epochs 5] [--mle-steps 2000]

Each network is trained from its own seed; the data (one tutoring set, as in the experiment) is
made once. Prints one JSON object.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--networks", type=int, default=2, help="paper-sized networks to time")
    ap.add_argument("--epochs", type=int, default=5, help="epochs timed per network")
    ap.add_argument("--mle-steps", type=int, default=2000, help="MLE steps timed per network")
    args = ap.parse_args()

    from seqbook import config
    from seqbook.dynamics import network_mle
    from seqbook.experiments import tani2014_chaos as C
    from seqbook.nn import Adam, fit

    cfg = C.settings("paper")
    out: dict = {"settings": {k: cfg[k] for k in ("n_networks", "n_sequences", "n_transitions",
                                                   "speed", "epochs", "imagery_transitions",
                                                   "mle_samples", "mle_steps")}}  # fmt: skip
    c = time.process_time()
    demos, coding = C.tutoring_data("50", 123, cfg["n_sequences"], cfg["n_transitions"],
                                    cfg["speed"], cfg["som_epochs"])  # fmt: skip
    out["data_cpu_s"] = time.process_time() - c
    out["steps_per_sequence"] = float(demos.lengths.mean())
    batch = C.training_batch(demos, coding)
    x0 = coding.encode(demos.sense[:, 0])
    per_epoch, per_mle_step, imagery_s = [], [], []
    steps = int(round(cfg["imagery_transitions"] * C.STEPS_PER_TRANSITION / cfg["speed"]))
    for k in range(args.networks):
        model = C.make_network(coding, cfg["n_sequences"], tau_slow=C.TAU_SLOW, seed=k)
        c = time.process_time()
        fit(model, batch, Adam(cfg["lr"]), args.epochs, loss_kwargs={"mix": cfg["mix"]})
        per_epoch.append((time.process_time() - c) / args.epochs)
        m = C.as_float64(model)
        u0 = np.asarray(m.initial_state(index=np.arange(cfg["n_sequences"])).u)
        c = time.process_time()
        C.imagery(m, coding, u0, steps, x0=x0)
        imagery_s.append(time.process_time() - c)
        c = time.process_time()
        network_mle(m, "slow", method="conditional", steps=args.mle_steps,
                    n_samples=cfg["mle_samples"], rng=config.rng(k))  # fmt: skip
        per_mle_step.append((time.process_time() - c) / args.mle_steps)
    e, s, i = float(np.mean(per_epoch)), float(np.mean(per_mle_step)), float(np.mean(imagery_s))
    reading = s * (cfg["mle_steps"])
    train = e * cfg["epochs"]
    net = {
        "full": train + 4 * reading + 2 * i,  # both readings × both levels, imagery, lesion
        "transitions": train + i,
        "tau": train + 2 * reading + i,
    }
    n = cfg["n_networks"]
    total = n * (net["full"] + 2 * net["transitions"] + 2 * net["tau"]) + 5 * out["data_cpu_s"]
    out.update(
        epoch_cpu_s=per_epoch, mle_step_cpu_s=per_mle_step, imagery_cpu_s=imagery_s,
        network_cpu_s={k: round(v, 1) for k, v in net.items()},
        protocol_cpu_hours=round(total / 3600, 1),
        protocol_hours_on={str(c): round(total / 3600 / c, 2) for c in (1, 2, 8, 32, 100)},
    )  # fmt: skip
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
