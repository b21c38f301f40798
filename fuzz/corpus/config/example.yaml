# livgo configuration. Every section is optional: a missing key keeps its default, an unknown
# key is an error. `livgo config show` prints every key with its effective value.
log:
  level: info   # trace, debug, info, warn, error, off
