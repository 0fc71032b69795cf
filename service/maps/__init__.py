"""Maps: registration (canonical JSON, content id), limits and building, the byte-sized cache.

The canonical map lives in the state store; built maps are this process's cache.
"""
