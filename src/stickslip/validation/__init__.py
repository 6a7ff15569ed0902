"""Reproductions of published results: Tang et al. (2017), figure by figure."""
