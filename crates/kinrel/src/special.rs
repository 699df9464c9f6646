//! Special functions: the standard normal cdf, survival function and quantile.
