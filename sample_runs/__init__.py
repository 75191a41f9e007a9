"""Bundled sample inputs: sample line, vehicles, records, campaigns, with the scripts that made them."""
