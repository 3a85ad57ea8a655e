// The version merges and resumes compare: the release number and, when built from a git
// checkout, the commit it was configured at ("0.6.0+g1234abcd5678", "-dirty" with local edits).
#pragma once

const char* kettleVersion();
