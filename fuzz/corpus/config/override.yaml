a.nested.x=5
a:
  i: notanint
