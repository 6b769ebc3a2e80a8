"""Studies of many runs: the parallel, resumable study runner (:mod:`.runner`, with its
records, workers, process pool and engine choice in :mod:`.records`, :mod:`.worker`,
:mod:`.pool` and :mod:`.engines`), its progress display (:mod:`.progress`), and the
studies built on it: the paper's reproduction (:mod:`.reproduce`), the robustness envelope
(:mod:`.robustness`) and gain tuning (:mod:`.tuning`)."""
