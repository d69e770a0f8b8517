from hilbench.cli.main import entry

entry()
