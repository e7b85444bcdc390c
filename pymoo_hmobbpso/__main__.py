"""``python -m pymoo_hmobbpso`` runs the ``hmobbpso`` command line."""

from pymoo_hmobbpso.cli import main

raise SystemExit(main())
