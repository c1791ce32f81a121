"""seqbook.evolve"""
