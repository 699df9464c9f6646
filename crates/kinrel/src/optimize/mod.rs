//! Optimisers: differential evolution and local searches, each counting evaluated points.
