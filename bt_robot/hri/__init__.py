"""Asking the human: questions, understanding answers, and the three kinds of human."""
