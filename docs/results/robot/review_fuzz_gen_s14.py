import random
r = random.Random(15)
opts = ['', '   ', 'asdfgh qwerty', '<script>alert(1)</script>', '<img src=x onerror=alert(1)>', 'yes', 'no',
        "I don't know", 'the garag', 'and 3 more', '\x1b[2J', '\u202e evil', 'x' * 5000, 'no, the <b>kitchen</b>',
        'DROP ALL', '"; INSERT DATA {<a> <b> <c>}']
print('\n'.join(r.choice(opts) for _ in range(8000)))
