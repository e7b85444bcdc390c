"""``python -m pymoo_hmobbpso`` runs the ``hmobbpso`` command line."""

from pymoo_hmobbpso.app.cli import main

raise SystemExit(main())
