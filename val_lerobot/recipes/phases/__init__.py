"""The phases of a recipe: each reads earlier artifacts, writes its own, and marks itself done.

collect -> represent -> afford -> offline -> online -> evaluate. A phase that finds its
DONE.json is skipped; a phase that finds a checkpoint resumes from it; a phase whose `path` is
set loads that artifact instead of training.
"""
