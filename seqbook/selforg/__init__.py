"""seqbook.selforg"""
