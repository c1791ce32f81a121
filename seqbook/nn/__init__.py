"""seqbook.nn"""
