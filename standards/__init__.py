"""One module (and data file) per standard and edition, with the clause or table of each constant."""
