"""Pure text renderers: data in, strings out (no Textual, no clock), tested with exact strings."""
