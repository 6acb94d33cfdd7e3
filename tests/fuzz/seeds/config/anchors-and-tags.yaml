a: &x {b: 1}
c: *x
d: !!str 3
e: [1, [2, [3]]]
? complex
: key
