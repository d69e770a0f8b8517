import sys

from hilbench.cli.main import main

sys.exit(main())
