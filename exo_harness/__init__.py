"""The evaluation harness: controllers on environments, scenarios, metrics, comparisons and the ``exo`` command line."""
