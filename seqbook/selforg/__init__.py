"""The self-organising sequence memory of Araújo & Barreto (2002).

``SequenceMemory`` learns sequences in one pass (feedforward weights store the items, lateral
weights their order); ``recall`` reproduces them in a closed loop with a plant and a sensor;
``symbols`` turns letter sequences into states for toy examples.
"""

from seqbook.selforg.network import SequenceMemory
from seqbook.selforg.recall import Recall, continuation, lookup, recall, trajectory_mse

__all__ = ["SequenceMemory", "Recall", "recall", "lookup", "continuation", "trajectory_mse"]
