"""Map sources: the built-in demo district and the Moving AI benchmark parser.

Built on core only.
"""
