"""seqbook.tasks"""
