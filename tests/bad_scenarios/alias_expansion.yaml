# aliases that expand to 12^6 (about 3 million) values: under the 5,000,000 limit, but slow to build;
# refused at the alias that would take the values aliases add beyond 1,000,000
# expect: a5[2] (line 10): aliases add more than 1,000,000 values to those written in the file (exponential aliases?)
name: t
a0: &a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol, lol, lol, lol]
a1: &a1 [*a0, *a0, *a0, *a0, *a0, *a0, *a0, *a0, *a0, *a0, *a0, *a0]
a2: &a2 [*a1, *a1, *a1, *a1, *a1, *a1, *a1, *a1, *a1, *a1, *a1, *a1]
a3: &a3 [*a2, *a2, *a2, *a2, *a2, *a2, *a2, *a2, *a2, *a2, *a2, *a2]
a4: &a4 [*a3, *a3, *a3, *a3, *a3, *a3, *a3, *a3, *a3, *a3, *a3, *a3]
a5: &a5 [*a4, *a4, *a4, *a4, *a4, *a4, *a4, *a4, *a4, *a4, *a4, *a4]
