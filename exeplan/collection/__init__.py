"""Collection: HIT design, AMT ingest, quality control, the corpus store, the simulated crowd, export."""
