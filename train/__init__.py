"""Training: one run (:mod:`train.run`) and the studies of many runs (:mod:`train.studies`)."""
