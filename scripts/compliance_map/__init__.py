"""The tendon-compliance map (docs/compliance-map.md): elastic- vs rigid-tendon HillMuscle
runs over a grid of tendon slack length, tendon strain, movement duration, activation and
direction, on a dask.distributed cluster."""
