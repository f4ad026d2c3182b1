"""Evaluation: tasks given as expert goal images in held-out scenes, success judged by the env."""
