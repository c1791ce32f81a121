"""seqbook.dynamics"""
