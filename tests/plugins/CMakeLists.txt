# Test-only stage plugins (never shipped in plugins/).
