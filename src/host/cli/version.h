// The version merges and resumes compare: the release number and, when built from a git
// checkout, the commit ("0.6.0+g1234abcd5678"; "-dirty-<hash of the diff>" with local edits).
// Written at build time by cmake/write_version.cmake.
#pragma once

const char* kettleVersion();
