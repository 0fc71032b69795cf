"""The Redis store's Lua scripts: reads of intent records, counts, expiry and the change log.

Each runs on the server in one step, so what it reads is one instant of the map's keys.
:data:`RECORDS_LUA` gathers records (all active, one, or a candidate's neighbours); for the
neighbours it reads only the start tiers' departures that can overlap the candidate's time
(:data:`~service.store.redis_keys.START_TIERS_S`), and falls back to every active intent's
extent when the tiers do not hold every intent (records written by an older version).
"""

from __future__ import annotations

__all__ = ["COUNTS_LUA", "DROP_EXPIRED_LUA", "LOG_LUA", "RECORDS_LUA"]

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

COUNTS_LUA = """
local out = {redis.call('GET', KEYS[1]) or '0'}
for i = 2, #KEYS do
  out[#out + 1] = redis.call('ZCOUNT', KEYS[i], '(' .. ARGV[1], '+inf')
end
return out
"""

DROP_EXPIRED_LUA = """
-- KEYS: expiry, then ARGV[2] hashes, then sorted sets; ARGV: now, the count of hashes
local ids = redis.call('ZRANGEBYSCORE', KEYS[1], '-inf', ARGV[1])
local hashes = tonumber(ARGV[2])
for i = 1, #ids, 500 do
  local some = {unpack(ids, i, math.min(i + 499, #ids))}
  for k = 2, 1 + hashes do redis.call('HDEL', KEYS[k], unpack(some)) end
  for k = 2 + hashes, #KEYS do redis.call('ZREM', KEYS[k], unpack(some)) end
  redis.call('ZREM', KEYS[1], unpack(some))
end
return #ids
"""

LOG_LUA = """
local seq = redis.call('INCR', KEYS[1])
redis.call('ZADD', KEYS[2], seq, seq .. ' ' .. ARGV[1])
redis.call('ZREMRANGEBYSCORE', KEYS[2], '-inf', seq - tonumber(ARGV[2]))
return seq
"""
