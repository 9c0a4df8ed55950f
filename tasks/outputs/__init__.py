"""What a run leaves behind: result files and folders written whole or not at all
(:mod:`.results`), headless videos (:mod:`.render`, over :mod:`.overlays`, :mod:`.legend` and
:mod:`.clip`), rerun recordings with their viewer layout (:mod:`.rerun_log`, :mod:`.rerun_blueprint`,
read back by :mod:`.rerun_read`), progress on a terminal (:mod:`.progress`), and the executor
that spreads sweeps over processes or a Dask cluster (:mod:`.executor`)."""
