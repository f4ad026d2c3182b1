"""The recipe layer: `val-train recipe=NAME` runs collect -> represent -> afford -> offline -> online -> evaluate."""
