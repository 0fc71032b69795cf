"""The Redis store's Lua scripts: reads of intent records, counts, expiry and the change log.

Each runs on the server in one step, so what it reads is one instant of the map's keys.
:data:`RECORDS_LUA` gathers records (all active, one, or a candidate's neighbours); for the
neighbours it reads only the start tiers' departures that can overlap the candidate's time
(:data:`~service.store.redis_keys.START_TIERS_S`), and falls back to every active intent's
extent when the tiers do not hold every intent (records written by an older version).
:data:`COMMIT_LUA` inserts an accept's candidates, with their log entries, unless an intent
that may meet one was written since the caller checked (or the owners' bound would pass).

A script called on its own is :class:`StoredScript`: sent by its SHA1 (EVALSHA), and whole
(EVAL, which also caches it on the server) only when the server does not hold it (NOSCRIPT: a
restarted or flushed server). Scripts queued in a MULTI are sent whole: a NOSCRIPT there
could not be retried inside the transaction.
"""

from __future__ import annotations

import hashlib
from collections.abc import Sequence
from typing import Any

import redis
from redis.client import Pipeline

__all__ = [
    "COMMIT",
    "COMMIT_LUA",
    "DROP_EXPIRED_LUA",
    "LOG_LUA",
    "RECORDS",
    "RECORDS_LUA",
    "StoredScript",
]


class StoredScript:
    """A Lua script run by its SHA1, sent whole only when the server lacks it.

    >>> StoredScript("return 1").sha
    'e0e1f9fabfc9d4800c877a703b823ac0578ff8db'
    """

    def __init__(self, text: str) -> None:
        self.text = text
        self.sha = hashlib.sha1(text.encode()).hexdigest()

    def run(self, client: redis.Redis | Pipeline, keys: Sequence[str], args: Sequence[Any]) -> Any:
        """EVALSHA on ``client`` (a client, or a pipeline not in MULTI); EVAL after NOSCRIPT."""
        try:
            return client.evalsha(self.sha, len(keys), *keys, *args)
        except redis.exceptions.NoScriptError:
            return client.eval(self.text, len(keys), *keys, *args)


RECORDS_LUA = """
-- KEYS: expiry, documents, extents, owners, ovns, change counter, start tiers...
-- ARGV: after, mode ('one' id | 'all' | 'near' box4 starts expires tier-spans...)
local after = tonumber(ARGV[1])
local out = {redis.call('GET', KEYS[6]) or '0'}
local function add(id, expires)
  local document = redis.call('HGET', KEYS[2], id)
  if not document or tonumber(expires) <= after then return end
  out[#out + 1] = id
  out[#out + 1] = expires
  out[#out + 1] = document
  out[#out + 1] = redis.call('HGET', KEYS[3], id)
  out[#out + 1] = redis.call('HGET', KEYS[4], id)
  out[#out + 1] = redis.call('HGET', KEYS[5], id)
end
if ARGV[2] == 'one' then
  local expires = redis.call('ZSCORE', KEYS[1], ARGV[3])
  if expires then add(ARGV[3], expires) end
  return out
end
if ARGV[2] == 'all' then
  local live = redis.call('ZRANGEBYSCORE', KEYS[1], '(' .. ARGV[1], '+inf', 'WITHSCORES')
  for i = 1, #live, 2 do add(live[i], live[i + 1]) end
  return out
end
local min_x, min_y = tonumber(ARGV[3]), tonumber(ARGV[4])
local max_x, max_y = tonumber(ARGV[5]), tonumber(ARGV[6])
local starts, expires = tonumber(ARGV[7]), tonumber(ARGV[8])
local function consider(id, ends)
  local packed = redis.call('HGET', KEYS[3], id)
  if packed and #packed == 40 then
    local x0, y0, x1, y1, s = struct.unpack('<ddddd', packed)
    if not (x0 <= max_x and min_x <= x1 and y0 <= max_y and min_y <= y1
      and s <= expires and starts <= tonumber(ends)) then return end
  end
  add(id, ends)
end
local tiers = #KEYS - 6
local indexed = 0
for k = 1, tiers do indexed = indexed + redis.call('ZCARD', KEYS[6 + k]) end
if indexed == redis.call('ZCARD', KEYS[1]) then
  for k = 1, tiers do
    local lowest = '-inf'  -- a second's slack: Lua writes numbers with 14 digits
    if ARGV[8 + k] ~= 'inf' then lowest = starts - tonumber(ARGV[8 + k]) - 1 end
    local ids = redis.call('ZRANGEBYSCORE', KEYS[6 + k], lowest, ARGV[8])
    for i = 1, #ids do
      local ends = redis.call('ZSCORE', KEYS[1], ids[i])
      if ends then consider(ids[i], ends) end
    end
  end
  return out
end
local from = '(' .. ARGV[1]  -- not every intent is in a tier: every active one's extent
if starts > after then from = ARGV[7] end  -- none that ends before it starts
local live = redis.call('ZRANGEBYSCORE', KEYS[1], from, '+inf', 'WITHSCORES')
for i = 1, #live, 2 do consider(live[i], live[i + 1]) end
return out
"""

_DROP_EXPIRED_FUNCTION = """
local function drop_expired(now, last_hash, first_set, last_set)
  -- KEYS[1] the expiry set, KEYS[2..last_hash] hashes, KEYS[first_set..last_set] sorted sets
  local ids = redis.call('ZRANGEBYSCORE', KEYS[1], '-inf', now)
  for i = 1, #ids, 500 do
    local some = {unpack(ids, i, math.min(i + 499, #ids))}
    for k = 2, last_hash do redis.call('HDEL', KEYS[k], unpack(some)) end
    for k = first_set, last_set do redis.call('ZREM', KEYS[k], unpack(some)) end
    redis.call('ZREM', KEYS[1], unpack(some))
  end
  return #ids
end
"""

DROP_EXPIRED_LUA = (
    _DROP_EXPIRED_FUNCTION
    + """
-- KEYS: expiry, then ARGV[2] hashes, then sorted sets; ARGV: now, the count of hashes
local hashes = tonumber(ARGV[2])
return drop_expired(ARGV[1], 1 + hashes, 2 + hashes, #KEYS)
"""
)

LOG_LUA = """
local seq = redis.call('INCR', KEYS[1])
redis.call('ZADD', KEYS[2], seq, seq .. ' ' .. ARGV[1])
redis.call('ZREMRANGEBYSCORE', KEYS[2], '-inf', seq - tonumber(ARGV[2]))
return seq
"""

COMMIT_LUA = (
    _DROP_EXPIRED_FUNCTION
    + """
-- KEYS: expiry, documents, extents, owners, ovns, change counter, change log, start tiers (5),
--       then the owners' intent sets
-- ARGV: seen, now, retained changes, most owned (-1: no bound), candidates, then for each
--       (STRIDE): id, expiry, document, packed extent or '', owner or '', ovn or '',
--       start tier (1-based), departure, owner's set (1-based, 0: none), log entry, its member
local seen, now = tonumber(ARGV[1]), tonumber(ARGV[2])
local retained, most = tonumber(ARGV[3]), tonumber(ARGV[4])
local count, stride, tiers, sets = tonumber(ARGV[5]), 11, 8, 13
local function field(k, f) return ARGV[5 + (k - 1) * stride + f] end
local seq = tonumber(redis.call('GET', KEYS[6]) or '0')
local function may_meet(header)
  local box = header.extent
  for k = 1, count do
    local packed = field(k, 4)
    if box == cjson.null or packed == '' then return true end
    local x0, y0, x1, y1, s = struct.unpack('<ddddd', packed)
    if box[1] <= x1 and x0 <= box[3] and box[2] <= y1 and y0 <= box[4]
      and box[5] <= tonumber(field(k, 2)) and s <= header.expires_at_s then return true end
  end
  return false
end
if seq ~= seen then  -- what changed since the check: none that may meet, or the caller looks
  if seq < seen then return {'changed', seq} end
  local entries = redis.call('ZRANGEBYSCORE', KEYS[7], '(' .. seen, seq)
  if #entries ~= seq - seen then return {'changed', seq} end
  for i = 1, #entries do
    local entry = entries[i]
    local from = string.find(entry, ' ', 1, true) + 1
    local header = cjson.decode(string.sub(entry, from, string.find(entry, '\\n', from, true) - 1))
    if header.kind ~= 'deleted' and may_meet(header) then return {'changed', seq} end
  end
end
if most >= 0 then  -- the owners' active intents with the candidates, within the bound
  local counts, over = {'owned', seq}, false
  for j = sets, #KEYS do
    local active = redis.call('ZCOUNT', KEYS[j], '(' .. ARGV[2], '+inf')
    local added = 0
    for k = 1, count do
      if tonumber(field(k, 9)) == j - sets + 1 then added = added + 1 end
    end
    if active + added > most then over = true end
    counts[#counts + 1] = active
  end
  if over then return counts end
end
drop_expired(ARGV[2], 5, tiers, sets - 1)
for k = 1, count do
  local id = field(k, 1)
  redis.call('HSET', KEYS[2], id, field(k, 3))
  redis.call('ZADD', KEYS[1], field(k, 2), id)
  redis.call('ZADD', KEYS[tiers + tonumber(field(k, 7)) - 1], field(k, 8), id)
  if field(k, 4) ~= '' then redis.call('HSET', KEYS[3], id, field(k, 4)) end
  if field(k, 6) ~= '' then redis.call('HSET', KEYS[5], id, field(k, 6)) end
  local owner_set = tonumber(field(k, 9))
  if owner_set > 0 then
    local key = KEYS[sets + owner_set - 1]
    redis.call('HSET', KEYS[4], id, field(k, 5))
    redis.call('ZADD', key, field(k, 2), field(k, 11))
    redis.call('ZREMRANGEBYSCORE', key, '-inf', ARGV[2])
  end
  local number = redis.call('INCR', KEYS[6])
  redis.call('ZADD', KEYS[7], number, number .. ' ' .. field(k, 10))
  redis.call('ZREMRANGEBYSCORE', KEYS[7], '-inf', number - retained)
end
return {'done', seq + count}
"""
)

RECORDS = StoredScript(RECORDS_LUA)
COMMIT = StoredScript(COMMIT_LUA)
