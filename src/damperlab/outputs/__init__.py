"""What damperlab promises about your files: atomic outputs, inputs never overwritten (issue 17).

Every file damperlab writes goes through this package:

* **Atomic.** The content is written to a temporary file in the target's own
  folder (``.NAME.XXXX.part``) and moved into place with :func:`os.replace` only
  when it is complete. A run that is killed leaves the previous file or the
  complete new one, never a part; two runs writing one path leave one complete
  file (the last to finish). SIGINT and SIGTERM remove the temporary file; after
  SIGKILL it may stay behind (hidden, ending in ``.part``) and can be deleted.
* **Inputs are never overwritten.** While a command runs (:func:`command_session`),
  every file it reads is noted (:func:`note_input`); an output that resolves
  (symlinks, relative paths) to one of them is refused, naming both paths.
* **Foreign files need --force.** An existing file that damperlab did not write
  (see :func:`is_own_file`: the text ``written by damperlab`` near its start, or
  the exact header row of a simulation/ride CSV) is only replaced with
  ``--force``; replacing damperlab's own earlier output is said once on stderr.
* **Report folders** holding files damperlab did not write are refused without
  ``--force``; damperlab never deletes anything in them.
* **Sidecars** (issue 27). The metadata of a table go into the JSON sidecar ``<file>.json``
  (``run.csv.json``) that says inside that it is damperlab's: the key :data:`SIDECAR_KEY`
  (``"damperlab_sidecar": 1``), or, in sidecars written before that key, a ``written_by``
  value that starts with :data:`MARK` (no other JSON starts so). A JSON file there that says
  neither is the user's: damperlab refuses, before any work and with or without ``--force``,
  to write a table whose sidecar would replace it (:func:`check_sidecar`). The reader takes
  ``run.csv.json`` as the record's metadata by its name (damperlab's, or one the user wrote for
  it), but ``run.json`` only when it says it is damperlab's sidecar; a user's own ``run.json``
  is left alone (:func:`damperlab.measurements.measurement.sidecar_of`).
* **A file is what its name says** (issue 27). A table is written in the format its
  extension names (:data:`TABLE_SUFFIXES`: CSV, Excel through openpyxl, MATLAB through
  :func:`scipy.io.savemat`, Parquet through pyarrow) by the one writer :func:`write_columns`,
  a figure in png, pdf or svg (:data:`FIGURE_SUFFIXES`, :func:`save_figure`); any other
  extension is refused before any work (:func:`check_format`). The binary tables carry
  no readable mark and are known as damperlab's by their folder's :data:`REGISTRY`.

Outside a command session (the Python API) writes are still atomic, but there
is no input list and no ownership check: the caller decides what to overwrite.

The modules, each with one job: :mod:`.session` (the running command, its inputs and warnings),
:mod:`.ownership` (whose file is this; the checks before any work), :mod:`.formats` (the extensions damperlab
writes), :mod:`.atomic` (atomic writes), :mod:`.sidecars` (a table's JSON sidecar), :mod:`.tables` (the one
table writer and reader), :mod:`.figures` (saving a figure).
"""
from .atomic import atomic_folder, atomic_open, atomic_path, register_own_file, write_bytes, write_text
from .figures import save_figure
from .formats import FIGURE_SUFFIXES, SET_FILE_SUFFIXES, TABLE_SUFFIXES, check_format
from .ownership import (
    REGISTRY,
    SIDECAR_KEY,
    SIDECAR_VERSION,
    check_output,
    check_output_folder,
    is_damperlab_sidecar,
    is_own_file,
    read_sidecar,
    register_header_loader,
    register_own_header,
    sidecar_path,
)
from .session import MARK, command_session, current_command, mark_line, note_input, warn
from .sidecars import check_sidecar, write_sidecar
from .tables import XLSX_MAX_ROWS, read_columns, write_columns

__all__ = ["MARK", "mark_line", "command_session", "note_input", "is_own_file", "check_output",
           "check_output_folder", "register_own_file", "atomic_path", "atomic_folder", "atomic_open", "write_text",
           "write_bytes", "save_figure", "register_own_header", "register_header_loader", "current_command", "warn",
           "TABLE_SUFFIXES", "FIGURE_SUFFIXES", "SET_FILE_SUFFIXES", "check_format", "REGISTRY", "XLSX_MAX_ROWS",
           "SIDECAR_KEY", "SIDECAR_VERSION", "sidecar_path", "read_sidecar", "is_damperlab_sidecar", "check_sidecar",
           "write_sidecar", "write_columns", "read_columns"]
