"""`python -m pmrl` runs the command line."""

from pmrl.cli import main

raise SystemExit(main())
