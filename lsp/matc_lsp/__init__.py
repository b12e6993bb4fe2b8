"""The matc language server (a later issue): speaks LSP, calls the compiler API."""
