"""The ``skyroute`` command line: serve, plan, batch, replay and demo (see ``skyroute --help``)."""
