"""What a run leaves behind: result files and folders written whole or not at all
(:mod:`.results`), headless videos (:mod:`.render`, over :mod:`.overlays` and :mod:`.clip`),
rerun recordings (:mod:`.rerun_log`), and the executor that spreads sweeps over processes or a
Dask cluster (:mod:`.executor`)."""
