base: .
set: {a: 1, a: 2}
axes: [{key: a, values: [1]}]
