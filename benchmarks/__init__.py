"""Side-by-side benchmarks with the peers (issue 5); not part of the test run. See benchmarks/README.md."""
