#!/usr/bin/env python3
"""Writes data/refiner/paraphrases.tsv: spoken requests with their intent and slots.

The corpus is generated from hand-written templates and varied the way speech
varies: politeness, hedges, fillers, word order, number forms ("55", "fifty
five", "fifty-five"), units (mph, miles an hour, km/h, kph), recogniser errors
("said speed", "lain keeping", "cruz control") and questions against commands.
The generator is seeded, so the file is reproducible:

    python3 scripts/gen_refiner_corpus.py > data/refiner/paraphrases.tsv

Columns: utterance, pending (the function awaiting a decision, or -), intent,
slots (JSON: speed/delta in mph, gap, gap_delta, enabled; a table function's
choices, e.g. direction), split.
The split is a deterministic fifth by FNV-1a hash of the utterance
(hash % 5 == 0 -> heldout); the held-out rows are never used to tune the
grammar nor to train the classifier (docs/refiner.md).
"""
import json
import random
import sys

rng = random.Random(20261214)
KMH_TO_MPH = 0.621371

ONES = ["zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten",
        "eleven", "twelve", "thirteen", "fourteen", "fifteen", "sixteen", "seventeen", "eighteen",
        "nineteen"]
TENS = ["", "", "twenty", "thirty", "forty", "fifty", "sixty", "seventy", "eighty", "ninety"]


def words(n):
    if n < 20:
        return ONES[n]
    if n < 100:
        t, o = divmod(n, 10)
        if o == 0:
            return TENS[t]
        return TENS[t] + rng.choice([" ", "-"]) + ONES[o]
    h, rest = divmod(n, 100)
    head = rng.choice(["one hundred", "a hundred"]) if h == 1 else ONES[h] + " hundred"
    if rest == 0:
        return head
    return head + rng.choice([" and ", " "]) + words(rest)


def say_number(n):
    return str(n) if rng.random() < 0.45 else words(n)


MPH_UNITS = ["", "", "mph", "miles an hour", "miles per hour", "MPH", "m p h"]
KMH_UNITS = ["km/h", "kilometers per hour", "kilometres an hour", "kph", "k m h", "km an hour"]


def speed_phrase(metric_ok=True, lo=25, hi=80, step=5):
    """A spoken speed and its value in mph."""
    if metric_ok and rng.random() < 0.22:
        v = rng.randrange(40, 131, 10)
        unit = rng.choice(KMH_UNITS)
        return f"{say_number(v)} {unit}", v * KMH_TO_MPH
    v = rng.randrange(lo, hi + 1, step) if rng.random() < 0.8 else rng.randrange(lo, hi + 1)
    unit = rng.choice(MPH_UNITS)
    return (f"{say_number(v)} {unit}".strip(), float(v))


def delta_phrase():
    if rng.random() < 0.2:
        v = rng.choice([5, 10, 15, 20])
        unit = rng.choice(KMH_UNITS)
        return f"{say_number(v)} {unit}", v * KMH_TO_MPH
    v = rng.choice([2, 3, 5, 5, 5, 10, 10, 15])
    unit = rng.choice(["", "", "mph", "miles an hour", "miles per hour"])
    return (f"{say_number(v)} {unit}".strip(), float(v))


def pick(*options):
    return rng.choice(options)


# Speech around a request.
COMMAND_PRE = ["", "", "", "um ", "uh ", "so ", "okay ", "hey ", "hey car ", "could you ",
               "can you ", "would you ", "please ", "could you please ", "i'd like you to ",
               "i want you to ", "can you please ", "would you mind if you ", "uh could you ",
               "right, ", "ok so um ", "hmm ", "go ahead and ", "just "]
QUESTION_PRE = ["", "", "", "um ", "uh ", "so ", "hey ", "hey car ", "quick question ",
                "okay so ", "hmm ", "just wondering ", "tell me ", "so uh ", "like "]
SUFFIX = ["", "", "", "", " please", " thanks", " for me", " now", " if you can", " right now",
          " ok", " thank you", " will you"]


def command(text):
    pre = rng.choice(COMMAND_PRE)
    return f"{pre}{text}{rng.choice(SUFFIX)}"


def question(text):
    pre = rng.choice(QUESTION_PRE)
    suf = rng.choice(["", "", "", " right now", " at the moment", " please"])
    return f"{pre}{text}{suf}"


# Recogniser slips: a word heard as its near-homophone.
SLIPS = [("set speed", "said speed"), ("set the speed", "set this speed"), ("set", "sit"),
         ("cruise", "cruz"), ("lane", "lain"), ("speed", "sped"), ("following", "follow in"),
         ("to ", "too "), ("keeping", "keep in"), ("recommend", "reckon mend"), ("miles", "mile"),
         ("distance", "distant"), ("before", "be for"), ("weather", "whether"), ("slower", "slow"),
         ("faster", "fast her")]


def slip(text):
    if rng.random() < 0.16:
        a, b = rng.choice(SLIPS)
        if a in text:
            return text.replace(a, b, 1)
    return text


def fillers(text):
    # A filler or restart inside the sentence.
    if rng.random() < 0.18:
        ws = text.split()
        if len(ws) > 2:
            i = rng.randrange(1, len(ws))
            ws.insert(i, rng.choice(["uh", "um", "like", "er", "you know", "I mean"]))
            text = " ".join(ws)
    return text


def surface(text, is_question):
    text = fillers(slip(text))
    r = rng.random()
    if r < 0.3:
        text = text[:1].upper() + text[1:]
    if is_question and rng.random() < 0.5:
        text += "?"
    elif rng.random() < 0.25:
        text += rng.choice([".", "!", ","])
    return text


ROWS = []


def add(text, intent, slots=None, pending="-", is_question=False):
    ROWS.append((surface(" ".join(text.split()), is_question), pending, intent, slots or {}))


GOOD = ["good", "safe", "sensible", "reasonable", "right", "decent", "comfortable", "ok", "proper"]
HERE = ["", "here", "on this road", "right now", "in this weather", "in this rain", "in this fog",
        "for these conditions", "on this stretch", "at the moment"]


def recommend():
    for _ in range(130):
        h = rng.choice(HERE)
        g = rng.choice(GOOD)
        s, _v = speed_phrase()
        t = pick(
            f"what's a {g} speed {h}", f"what is a {g} speed to drive {h}",
            f"how fast should i {pick('go', 'be going', 'drive', 'be driving')} {h}",
            f"what speed {pick('do you', 'would you')} {pick('recommend', 'suggest', 'advise')} {h}",
            f"recommend a speed {h}", f"suggest a {g} speed", f"give me a speed recommendation {h}",
            f"what would you {pick('go', 'drive', 'do', 'set')} {h}",
            f"how fast is too fast {h}", f"is {s} {pick('ok', 'okay', 'safe', 'too fast', 'fine')} {h}",
            f"would {s} be {pick('ok', 'safe', 'too fast', 'alright')} {h}",
            f"can i {pick('go', 'do', 'drive at')} {s} {h}",
            f"should i {pick('slow down', 'go slower', 'speed up', 'go faster', 'ease off')} {h}",
            f"am i going too fast {h}", f"am i {pick('ok', 'alright', 'fine')} at this speed",
            f"what speed makes sense {h}", f"what pace should i keep {h}",
            f"any {pick('advice', 'suggestions', 'tips')} on {pick('speed', 'how fast to go')}",
            f"what do you think a {g} speed is {h}", f"how quick should i be going {h}",
            f"what should i set the cruise to {h}", f"what should my speed be {h}",
            f"is this speed {pick('ok', 'safe', 'alright', 'too much')} {h}",
            f"is it safe to go {pick('faster', 'quicker', 'any faster')} {h}",
            f"what's the {pick('best', 'ideal', 'safest', 'right')} speed {h}",
            f"i wonder what speed i should {pick('do', 'go', 'drive')} {h}",
            f"do you think i should {pick('slow down', 'go faster', 'speed up')} {h}",
            f"{pick('speed', 'a speed')} {pick('advice', 'suggestion', 'recommendation')} please",
            f"tell me a {g} speed {h}", f"what speed {pick('should', 'would', 'could')} i do {h}",
            f"how fast {pick('would', 'do')} you {pick('go', 'drive')} {h}",
            f"help me pick a speed {h}", f"what's safe {h} speed wise",
            f"should i be going {pick('slower', 'faster')} {h}",
            f"is {pick('it ok', 'it fine', 'it safe')} to {pick('do', 'go')} {s} {h}",
        )
        add(question(t), "recommend_speed", is_question=True)


SET_VERB = ["set the speed to", "set speed to", "set my speed to", "set cruise to",
            "set the cruise control to", "change the set speed to", "put the cruise on",
            "set it to", "make the speed", "cruise at", "go", "drive at", "hold", "keep it at",
            "bring the speed to", "target", "change my speed to", "adjust the speed to",
            "set the cruise at", "put it at", "i want to go", "i'd like to do", "let's do",
            "let's go", "can we do", "make it", "speed", "cruise control", "go at", "maintain",
            "slow down to", "lower it to", "bring it down to", "speed up to", "raise it to",
            "bump it up to", "take it down to", "drop it to", "increase the speed to"]


def set_speed():
    for _ in range(180):
        s, v = speed_phrase()
        verb = rng.choice(SET_VERB)
        if rng.random() < 0.12:
            t = pick(f"{s} please", f"{s} on the cruise", f"cruise {s}", f"speed {s}",
                     f"{s} is what i want", f"set {s}")
        elif rng.random() < 0.1:
            t = f"i want the speed {pick('at', 'set to', 'on')} {s}"
        else:
            t = f"{verb} {s}"
        add(command(t), "set_speed", {"speed": round(v, 2)})


UP_STEP = ["add {d}", "add {d} to the speed", "add another {d}", "go {d} faster", "{d} faster",
           "{d} more", "give me {d} more", "speed up by {d}", "increase the speed by {d}",
           "bump it up {d}", "bump it up by {d}", "up it by {d}", "raise it by {d}",
           "plus {d}", "another {d} please", "{d} quicker", "go up {d}", "up the speed {d}",
           "raise the speed by {d}", "put {d} on", "add on {d}", "increase by {d}"]
DOWN_STEP = ["take {d} off", "take off {d}", "knock {d} off", "knock off {d}", "drop it by {d}",
             "slow down by {d}", "{d} slower", "go {d} slower", "reduce by {d}", "{d} less",
             "lower the speed by {d}", "minus {d}", "take it down {d}", "drop {d}",
             "reduce the speed by {d}", "come down {d}", "decrease by {d}", "subtract {d}",
             "ease off {d}", "back it off by {d}", "bring it down by {d}"]
UP_PLAIN = ["speed up", "go faster", "a bit faster", "a little faster", "faster please",
            "pick up the pace", "speed it up a bit", "can we go a bit quicker", "increase the speed",
            "raise the speed a little", "bump the speed up", "go a touch faster", "up the speed"]
DOWN_PLAIN = ["slow down", "go slower", "a bit slower", "a little slower", "slow it down",
              "ease off a little", "reduce the speed", "lower the speed a bit", "bring it down a bit",
              "take it down a notch", "drop the speed a little", "decrease the speed", "slow down a touch"]


def adjust_speed():
    for _ in range(170):
        r = rng.random()
        if r < 0.35:
            d, v = delta_phrase()
            t = rng.choice(UP_STEP).format(d=d)
            add(command(t), "adjust_speed", {"delta": round(v, 2)})
        elif r < 0.7:
            d, v = delta_phrase()
            t = rng.choice(DOWN_STEP).format(d=d)
            add(command(t), "adjust_speed", {"delta": round(-v, 2)})
        elif r < 0.85:
            add(command(rng.choice(UP_PLAIN)), "adjust_speed", {"delta": 5.0})
        else:
            add(command(rng.choice(DOWN_PLAIN)), "adjust_speed", {"delta": -5.0})


def gap():
    for _ in range(120):
        r = rng.random()
        n = rng.randint(1, 4)
        if r < 0.35:
            t = pick(f"set the following distance to {say_number(n)}",
                     f"following distance {say_number(n)}", f"gap {say_number(n)}",
                     f"set the gap to {say_number(n)}", f"put the gap on {say_number(n)}",
                     f"change the following gap to {say_number(n)}",
                     f"distance setting {say_number(n)}", f"make the gap {say_number(n)}",
                     f"i want following distance {say_number(n)}",
                     f"switch the gap to {say_number(n)}", f"go to gap {say_number(n)}")
            add(command(t), "set_following_distance", {"gap": n})
        elif r < 0.65:
            t = pick("increase the following distance", "more room please",
                     "back off a bit", "give me more space", "stop tailgating",
                     "leave more space to the car ahead", "not so close to the car in front",
                     "drop back a bit", "more distance", "bigger gap", "longer gap",
                     "we're too close to the car ahead", "keep more distance", "too close",
                     "give the car in front more room", "increase the gap",
                     "further back from the car ahead", "don't follow so close",
                     "i'd like a bit more distance", "hang back a bit more")
            add(command(t), "set_following_distance", {"gap_delta": 1})
        elif r < 0.85:
            t = pick("follow closer", "shorter gap", "decrease the following distance",
                     "reduce the gap", "close the gap a bit", "smaller following distance",
                     "tighten the gap", "get a bit closer to the car ahead", "less distance",
                     "the gap is too big", "follow a bit tighter", "less room to the car in front")
            add(command(t), "set_following_distance", {"gap_delta": -1})
        else:
            far = rng.random() < 0.5
            t = pick("maximum following distance", "set the gap to the farthest",
                     "longest gap please", "max distance") if far else pick(
                "minimum following distance", "closest gap", "shortest gap please",
                "set the gap to minimum")
            add(command(t), "set_following_distance", {"gap": 4 if far else 1})


LK = ["lane keeping", "lane keep assist", "lane assist", "lane centering", "lane keep",
      "the lane keeping", "lane support", "steering assist", "lane departure assist",
      "the lane thing"]


def lane():
    for _ in range(110):
        k = rng.choice(LK)
        on = rng.random() < 0.55
        if rng.random() < 0.7:
            t = (pick(f"turn on {k}", f"turn {k} on", f"{k} on", f"enable {k}", f"switch on {k}",
                      f"activate {k}", f"put {k} back on", f"i want {k} on", f"start {k}",
                      f"engage {k}", f"can i have {k}")
                 if on else
                 pick(f"turn off {k}", f"turn {k} off", f"{k} off", f"disable {k}",
                      f"switch off {k}", f"deactivate {k}", f"i don't want {k}",
                      f"stop the {k}", f"shut off {k}", f"no more {k}", f"get rid of {k}"))
        else:
            t = (pick("keep me in my lane", "keep me in the lane", "help me stay in my lane",
                      "keep the car in the lane", "stay in your lane", "keep us centered",
                      "keep the car centred in the lane", "help me steer in the lane",
                      "hold the lane", "stay in the lane for me", "keep me between the lines",
                      "make sure i stay in lane")
                 if on else
                 pick("stop keeping me in the lane", "stop steering for me",
                      "let me steer myself", "stop nudging the wheel", "i'll steer myself",
                      "stop holding the lane", "quit steering", "let go of the steering"))
        add(command(t), "set_lane_keeping", {"enabled": on})


def scene():
    for _ in range(100):
        t = pick("what's the weather like", "is it raining", "is it foggy out", "how's the weather",
                 "what's the traffic like", "how's the traffic", "is the road busy",
                 "any pedestrians around", "are there people crossing", "what do you see",
                 "what can you see ahead", "describe the road", "describe the scene",
                 "how far can i see", "how's the visibility", "what's up ahead",
                 "anything ahead", "what's the road like", "is there traffic ahead",
                 "how many cars are ahead", "what are the road conditions", "is it wet out",
                 "is it sunny", "tell me what's around us", "what's going on out there",
                 "can you see any pedestrians", "is visibility ok", "is there fog",
                 "how busy is it", "what kind of road is this", "what's happening ahead",
                 "look at the road and tell me what you see", "are there cars in front",
                 "is anyone walking near the road", "what's it like out there",
                 "can you describe what's ahead")
        add(question(t), "query_scene", is_question=True)


def status():
    for _ in range(120):
        s, _v = speed_phrase(metric_ok=False)
        t = pick("what's my set speed", "what is the cruise set to", "what's the cruise set at",
                 "what speed is the cruise set to", "what's the speed limit here",
                 "what's the limit on this road", "how fast am i going", "what's my current speed",
                 "what's my following distance set to", "what is the following distance set at",
                 "what gap am i on", "what's the gap setting", "how far back am i set",
                 "is lane keeping on", "is lane assist active", "is the lane keeping turned on",
                 "what are my settings", "what's my speed", "what speed am i doing",
                 "tell me my set speed", "what's the current gap", "which following distance is set",
                 "is the cruise on", "what's the posted limit", "what speed have you set",
                 "what is my distance setting", "how close am i set to follow",
                 "what did you set the speed to", "is lane keep assist enabled",
                 f"is my speed set to {s}", f"is the cruise at {s}",
                 f"is the following distance on {say_number(rng.randint(1, 4))}",
                 "what's the set speed right now", "what's my gap at",
                 "do i have lane keeping on", "what's the status of lane keeping",
                 "what is my following distance", "how fast is the cruise set",
                 "remind me what my set speed is", "can you tell me the speed limit")
        add(question(t), "query_status", is_question=True)


def audit():
    for _ in range(100):
        t = pick("have i been here before", "was i here before", "have i driven this road before",
                 "do you remember this place", "have we been here before",
                 "did i come through here before", "what did i pick here last time",
                 "what speed did i choose last time", "what do i usually set in fog",
                 "what do i normally set in the rain", "show my history", "what have i chosen before",
                 "what did i do here last time", "been here before", "have i driven here before",
                 "do you know if i've been on this road", "what speed did i go here last time",
                 "what did i set the last time i was here", "remind me what i chose here before",
                 "what did i usually accept in rain", "have i passed through here",
                 "do we know this road", "is this somewhere i've been", "what was my speed here before",
                 "have i been on this stretch", "did i drive this way before",
                 "what do i usually go in fog", "what speeds have i picked before",
                 "show me my past choices", "do you recognise this road")
        add(question(t), "audit_history", is_question=True)


def explain():
    for _ in range(70):
        t = pick("why", "why that speed", "why do you say that", "how did you come up with that",
                 "explain", "explain that", "what's that based on", "why so slow", "why not faster",
                 "how come", "what's the reasoning", "why that number", "why is that",
                 "can you explain why", "how did you decide", "why would you say that",
                 "why that much", "why slower", "what makes you say that", "explain your reasoning",
                 "why did you suggest that", "where does that number come from")
        add(question(t), "explain", is_question=True)


PENDING = ["set_speed", "set_speed", "set_following_distance", "set_lane_keeping"]


def confirm():
    for _ in range(80):
        t = pick("yes", "yeah do it", "sure", "ok go ahead", "sounds good", "yes please", "yep",
                 "go for it", "that's fine", "alright", "yeah", "yes set it", "okay", "do it",
                 "please do", "confirm", "correct", "yeah that works", "sure thing",
                 "absolutely", "yes go ahead", "fine by me", "let's do it", "ok", "yup do that",
                 "yeah sounds right", "affirmative", "uh huh yes", "sure why not", "ok do that")
        add(f"{rng.choice(['', '', 'um ', 'uh ', 'hmm '])}{t}", "confirm",
            pending=rng.choice(PENDING))


def reject():
    for _ in range(70):
        t = pick("no", "no thanks", "nah", "leave it", "cancel", "don't", "not now",
                 "no keep it as is", "forget it", "never mind", "nope", "i'd rather not",
                 "no leave it", "no don't do that", "not right now", "no thank you",
                 "don't change anything", "skip it", "let's not", "no need", "cancel that",
                 "hold off", "no i'm fine", "leave it as it is")
        add(f"{rng.choice(['', '', 'um ', 'uh ', 'hmm '])}{t}", "reject",
            pending=rng.choice(PENDING))


def modify():
    for _ in range(100):
        if rng.random() < 0.8:
            s, v = speed_phrase()
            t = pick(f"make it {s} instead", f"how about {s}", f"no, {s}", f"actually {s}",
                     f"a bit lower, say {s}", f"a little higher, like {s}", f"can we do {s}",
                     f"maybe {s}", f"let's go with {s}", f"{s} instead", f"lower, {s}",
                     f"try {s}", f"hmm more like {s}", f"a bit less, maybe {s}",
                     f"slower, say {s}", f"a touch higher, {s}", f"what about {s}",
                     f"i'd prefer {s}", f"no make it {s}", f"rather {s}", f"{s} would be better",
                     f"bit lower, like {s}", f"go a bit higher, around {s}")
            add(t, "modify", {"speed": round(v, 2)}, pending="set_speed")
        else:
            n = rng.randint(1, 4)
            t = pick(f"make it {say_number(n)}", f"no, {say_number(n)}",
                     f"how about {say_number(n)}", f"actually {say_number(n)} instead",
                     f"{say_number(n)} instead")
            add(t, "modify", {"gap": n}, pending="set_following_distance")


def unknown():
    for _ in range(60):
        t = pick("turn up the radio", "what time is it", "play some music", "open the window",
                 "call mom", "how are you", "tell me a joke", "navigate home", "i'm hungry",
                 "find a gas station", "who won the game", "send a text to john",
                 "what's the capital of france", "read my messages", "turn on the heater",
                 "close the sunroof", "i need coffee", "skip this song", "what's for dinner",
                 "set an alarm for seven", "open the garage", "where's the nearest hotel")
        add(t, "unknown", is_question=False)


def steps_with_make_it():
    # "make it ten more" is a step though "make it ten" is a target.
    for _ in range(30):
        d, v = delta_phrase()
        up = rng.random() < 0.5
        t = rng.choice(["make it {d} more", "make it {d} faster", "make that {d} more",
                        "{d} more than that", "make it {d} higher"] if up else
                       ["make it {d} less", "make it {d} slower", "make that {d} less",
                        "{d} less than that", "make it {d} lower"]).format(d=d)
        add(command(t), "adjust_speed", {"delta": round(v if up else -v, 2)})


def unknown_in_car():
    # Requests the car could hear that no intent covers: climate, media,
    # navigation, phone, lights. (Lane changes were here until change_lane;
    # three other requests took their places, so the rows around them stay.)
    for _ in range(70):
        t = pick("what's the temperature outside", "make it warmer in here", "turn the ac down",
                 "set the temperature to 21", "turn on the wipers", "turn the headlights on",
                 "open the trunk", "dim the dashboard", "turn the seat heater off",
                 "overtake this truck", "take the next exit", "pull over here",
                 "how much fuel is left", "how far to the next exit", "what's my range",
                 "turn the volume down", "next track", "play the radio", "call home",
                 "read that text again", "open the sunroof", "lock the doors",
                 "heat my seat", "turn on the fan", "what road is this", "where are we",
                 "reroute around the traffic", "how long is the drive", "find a charger",
                 "turn the lights off", "mute the radio", "what's the battery at")
        add(command(t) if rng.random() < 0.5 else t, "unknown")


LANE_LEFT = ["the left lane", "the lane on the left", "the lane to my left", "the passing lane",
             "the fast lane", "the left hand lane"]
LANE_RIGHT = ["the right lane", "the lane on the right", "the lane to my right", "the slow lane",
              "the right hand lane"]


def lane_change():
    # change_lane, the first function added as a row of the ADAS table.
    for _ in range(70):
        left = rng.random() < 0.5
        side = rng.choice(LANE_LEFT if left else LANE_RIGHT)
        word = "left" if left else "right"
        t = pick(f"move to {side}", f"change to {side}", f"switch to {side}",
                 f"get into {side}", f"move over to {side}", f"go to {side}",
                 f"change lanes to the {word}", f"switch lanes to the {word}",
                 f"take {side}", f"merge into {side}", f"i want to be in {side}",
                 f"put us in {side}", f"move into {side}")
        add(command(t), "change_lane", {"direction": word})


def fnv1a(s):
    h = 2166136261
    for b in s.encode("utf-8"):
        h ^= b
        h = (h * 16777619) & 0xFFFFFFFF
    return h


def main():
    for gen in (recommend, set_speed, adjust_speed, gap, lane, scene, status, audit, explain,
                confirm, reject, modify, unknown, steps_with_make_it, unknown_in_car,
                lane_change):
        gen()
    seen = set()
    out = sys.stdout
    out.write("# utterance\tpending\tintent\tslots\tsplit\n")
    for text, pending, intent, slots in ROWS:
        key = (text.lower(), pending)
        if key in seen:
            continue
        seen.add(key)
        split = "heldout" if fnv1a(text) % 5 == 0 else "train"
        out.write(f"{text}\t{pending}\t{intent}\t{json.dumps(slots, sort_keys=True)}\t{split}\n")


if __name__ == "__main__":
    main()
