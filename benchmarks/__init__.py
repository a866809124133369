"""Side-by-side benchmarks of polevault against the tools a user would pick instead (``make bench``)."""
