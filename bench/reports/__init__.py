"""BENCHMARKS.md from the suites' results: one module a section, the targets table, the document.

:mod:`bench.reports.document` puts the sections together.
"""
