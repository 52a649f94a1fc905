//! A prost-build style builder for build scripts (filled in by the build-time issue).
