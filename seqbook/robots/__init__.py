"""seqbook.robots"""
