"""Fixed-rate trajectory executor: trajectory sampling and streaming to the joints."""
