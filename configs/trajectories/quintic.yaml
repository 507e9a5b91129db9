# Point to point: quintic from rest to rest.
type: quintic
params: {}
